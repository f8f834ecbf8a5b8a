//! `motorgear mesh-stiffness --pair sun-planet --crack-level 0.25 --json`: the time-varying
//! mesh stiffness (potential energy method, eqs 6-7) of one planet's mesh over a planet
//! revolution relative to the carrier.

use motorgear::gear::crack::{CrackModel, CrackProfile, ToothCrack};
use motorgear::gear::geometry::GearParams;
use motorgear::gear::mesh_stiffness::MeshKind;

/// Arguments of `mesh-stiffness`.
#[derive(clap::Args)]
pub struct MeshStiffnessArgs {
    /// The mesh: sun-planet or ring-planet.
    #[arg(long, default_value = "sun-planet")]
    pair: MeshKind,
    /// Crack level 0-1: cracked fraction of the face width (the paper's measure); 0 = healthy.
    #[arg(long, default_value_t = 0.0)]
    crack_level: f64,
    /// Crack depth at the cracked face relative to the deepest possible (0-1).
    #[arg(long, default_value_t = 0.5)]
    crack_depth_ratio: f64,
    /// Crack angle to the tooth centre-line (degrees).
    #[arg(long, default_value_t = 45.0)]
    crack_angle_deg: f64,
    /// The crack's compliance model: section (Tian's cut section, depth ratio below 1) or
    /// fracture (the edge crack's flexibility, depth ratio up to 1.8; sun mesh only).
    #[arg(long, default_value = "section")]
    crack_model: CrackModel,
    /// The crack's depth along the cracked width: parabolic (deepest at the face, none at
    /// its end) or uniform (full depth over the cracked width).
    #[arg(long, default_value = "parabolic")]
    crack_profile: CrackProfile,
    /// Cracked planet tooth (0-based).
    #[arg(long, default_value_t = 0)]
    crack_tooth: usize,
    /// Points over the planet revolution.
    #[arg(long, default_value_t = 2400)]
    points: usize,
    /// A JSON file of gear parameters (openapi.yaml `GearParams`; omitted fields default).
    #[arg(long, value_name = "FILE")]
    gear: Option<std::path::PathBuf>,
    /// Also draw the stiffness as SVG into this file: the healthy curve and, with a crack,
    /// the cracked one.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<std::path::PathBuf>,
    /// Print JSON: `{"pair": ..., "angle_rad": [...], "stiffness_n_per_m": [...], "summary": {...}}`.
    #[arg(long)]
    json: bool,
}

/// Runs `mesh-stiffness`.
pub fn run(args: MeshStiffnessArgs) -> Result<(), String> {
    let params: GearParams = match &args.gear {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?
        }
        None => GearParams::default(),
    };
    let crack = ToothCrack {
        planet: 0,
        tooth: args.crack_tooth,
        level: args.crack_level,
        depth_ratio: args.crack_depth_ratio,
        angle_deg: args.crack_angle_deg,
        model: args.crack_model,
        profile: args.crack_profile,
    };
    let doc =
        motorgear::gear::mesh_stiffness_report::report(&params, args.pair, &crack, args.points)
            .map_err(|e| e.to_string())?;
    if let Some(path) = &args.plot {
        let cracked = (crack.level > 0.0).then_some((&doc, crack.level));
        let healthy_crack = ToothCrack {
            level: 0.0,
            ..crack.clone()
        };
        let healthy = motorgear::gear::mesh_stiffness_report::report(
            &params,
            args.pair,
            &healthy_crack,
            args.points,
        )
        .map_err(|e| e.to_string())?;
        let svg = motorgear::plot::figures::mesh_stiffness_figure(&healthy, cracked)
            .map_err(|e| e.to_string())?;
        super::plots::write_svg(path, &svg)?;
        eprintln!("wrote {}", path.display());
    }
    if args.json {
        super::emit(&serde_json::to_string(&doc).map_err(|e| e.to_string())?)?;
    } else {
        let s = &doc.summary;
        super::emit(&serde_json::to_string_pretty(s).map_err(|e| e.to_string())?)?;
    }
    Ok(())
}
