//! What the options say about the gearbox ([`Kinematics`]): the paper's stage as an explicit preset, a stage
//! given by its four counts, a mesh order alone, or nothing (an unknown gearbox, whose
//! regular signal is then found in the data: [`crate::diagnostics::regular_lines`]).

use crate::diagnostics::kinematics::{KinematicsError, PlanetaryStage, Shaft};

use super::error::AnalysisError;
use super::options::{bad, AnalysisOptions, Gearbox, Kinematics, PeriodMethod, Target};

impl AnalysisOptions {
    /// The tooth and planet counts given, by option name.
    fn counts(&self) -> [(&'static str, Option<u32>); 4] {
        [
            ("zs", self.zs),
            ("zp", self.zp),
            ("zr", self.zr),
            ("planets", self.planets),
        ]
    }

    /// How much of the gearbox the options describe (after [`Self::validate`]: a partial
    /// stage without `gearbox` is rejected there and counts as unknown here).
    pub fn kinematics(&self) -> Kinematics {
        let given = self.counts().iter().filter(|(_, v)| v.is_some()).count();
        match (self.gearbox, given, self.mesh_order) {
            (Some(Gearbox::Paper), _, _) => Kinematics::Paper,
            (None, 4, _) => Kinematics::Given,
            (None, _, Some(_)) => Kinematics::MeshOrder,
            _ => Kinematics::Unknown,
        }
    }

    /// The planetary stage these options describe: the preset with the counts given over
    /// it, or the four counts given; None when the stage is not known.
    pub fn stage(&self) -> Option<PlanetaryStage> {
        match self.kinematics() {
            Kinematics::Paper | Kinematics::Given => Some(self.over(PlanetaryStage::PAPER)),
            Kinematics::MeshOrder | Kinematics::Unknown => None,
        }
    }

    /// `base` with the counts given over it.
    fn over(&self, base: PlanetaryStage) -> PlanetaryStage {
        PlanetaryStage {
            sun_teeth: self.zs.unwrap_or(base.sun_teeth),
            planet_teeth: self.zp.unwrap_or(base.planet_teeth),
            ring_teeth: self.zr.unwrap_or(base.ring_teeth),
            planets: self.planets.unwrap_or(base.planets),
        }
    }

    /// The target as a shaft of the stage.
    pub fn target_shaft(&self) -> Shaft {
        match self.target {
            Target::Encoder => self.encoder_shaft.shaft(),
            Target::Sun => Shaft::Sun,
            Target::Carrier => Shaft::Carrier,
            Target::Planet => Shaft::Planet,
        }
    }

    /// Target revolutions per encoder-shaft revolution (1 without a stage, where the target
    /// must be the encoder's shaft).
    pub fn ratio(&self) -> f64 {
        self.stage().map_or(1.0, |s| {
            s.ratio(self.encoder_shaft.shaft(), self.target_shaft())
        })
    }

    /// Mesh order per target revolution: `mesh_order`, else the stage's; None when unknown.
    pub fn mesh_order_value(&self) -> Option<f64> {
        self.mesh_order
            .or_else(|| self.stage().map(|s| s.mesh_order(self.target_shaft())))
    }

    /// A stage given in part (some counts without `gearbox`), a stage that cannot exist, a
    /// target other than the encoder's shaft without a stage, and `harmonics` without a mesh.
    pub(super) fn check_kinematics(&self) -> Result<(), AnalysisError> {
        let counts = self.counts();
        // Each count given on its own range first (the paper's values stand in for the
        // others only for this check: they are all in range).
        if let Err(e @ KinematicsError::BadCount { .. }) =
            self.over(PlanetaryStage::PAPER).validate()
        {
            return Err(bad(e.field(), e.to_string()));
        }
        let missing: Vec<&str> = counts
            .iter()
            .filter(|(_, v)| v.is_none())
            .map(|(n, _)| *n)
            .collect();
        if self.gearbox.is_none() && !missing.is_empty() && missing.len() < counts.len() {
            return Err(bad(
                missing[0],
                format!(
                    "a stage needs all of zs, zp, zr and planets: {} missing; give them, or gearbox=paper for the paper's stage (the counts given override its own)",
                    missing.join(", ")
                ),
            ));
        }
        if let Some(stage) = self.stage() {
            stage
                .validate()
                .map_err(|e| bad(e.field(), e.to_string()))?;
        } else if self.target_shaft() != self.encoder_shaft.shaft() {
            return Err(bad(
                "target",
                format!(
                    "averaging the {} needs the stage's kinematics from the {} encoder: give zs, zp, zr and planets, or gearbox=paper; without them the target is the encoder's shaft",
                    self.target_shaft(),
                    self.encoder_shaft.shaft()
                ),
            ));
        }
        if self.harmonics.is_some() && self.mesh_order_value().is_none() {
            return Err(bad(
                "harmonics",
                "harmonics counts mesh harmonics: it needs a mesh order (mesh_order, the tooth counts or gearbox=paper)",
            ));
        }
        Ok(())
    }

    /// The period methods that need a mesh order: `mesh`, and `track` without a
    /// `track_order`.
    pub(super) fn check_period_kinematics(&self) -> Result<(), AnalysisError> {
        if self.mesh_order_value().is_some() {
            return Ok(());
        }
        let describe =
            "describe the gearbox (zs, zp, zr and planets, gearbox=paper, or mesh_order)";
        match self.period_method {
            PeriodMethod::Mesh => Err(bad(
                "period_method",
                format!("period_method mesh needs the mesh order: {describe}, or use period_method autocorrelation"),
            )),
            PeriodMethod::Track if self.track_order.is_none() => Err(bad(
                "track_order",
                format!("order tracking of an unknown gearbox needs the tracked order: give track_order (orders of the encoder shaft, e.g. a strong line of the order spectrum), or {describe}"),
            )),
            _ => Ok(()),
        }
    }
}
