//! One shape for invalid input: the path of the offending member and why it is wrong.
//!
//! A check reports the member it knows by its own name (the gear's `x_ring`); every layer the
//! error passes outward through puts the name under which it holds that value in front (the
//! scenario's `gear` → `gear.x_ring`; a list and its index → `motor.bar_faults[0].bar`). The
//! names are the serde names of the documents, so the path is the member a user wrote.
//!
//! A bottom-layer utility: it knows nothing of its callers, so physics, scenarios and the
//! service all use it. The range checks repeated across the crate live here too
//! ([`finite`], [`positive`], [`non_negative`], [`in_range`]).

use std::borrow::Cow;
use std::fmt;

/// One step of a [`FieldPath`]: a member name or a list index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A member, as the document names it.
    Name(Cow<'static, str>),
    /// An element of a list (0-based).
    Index(usize),
}

/// Where an offending value sits, outermost member first; written `a.b[2].c`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct FieldPath(Vec<Segment>);

impl FieldPath {
    /// The path of one member.
    pub fn name(name: impl Into<Cow<'static, str>>) -> FieldPath {
        FieldPath(vec![Segment::Name(name.into())])
    }

    /// The steps, outermost first.
    #[cfg(test)]
    pub fn segments(&self) -> &[Segment] {
        &self.0
    }

    /// The outermost member's name, if the path starts with one.
    pub fn head(&self) -> Option<&str> {
        match self.0.first() {
            Some(Segment::Name(n)) => Some(n),
            _ => None,
        }
    }

    fn prefix(&mut self, segments: impl IntoIterator<Item = Segment>) {
        let mut front: Vec<Segment> = segments.into_iter().collect();
        front.append(&mut self.0);
        self.0 = front;
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Segment::Name(n) if i == 0 => write!(f, "{n}")?,
                Segment::Name(n) => write!(f, ".{n}")?,
                Segment::Index(k) => write!(f, "[{k}]")?,
            }
        }
        Ok(())
    }
}

/// An input value that cannot be used: where it is and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct FieldError {
    /// The offending member.
    pub path: FieldPath,
    /// What is wrong with it.
    pub reason: String,
}

impl FieldError {
    /// The member `name` is wrong because of `reason`.
    pub fn new(name: impl Into<Cow<'static, str>>, reason: impl Into<String>) -> FieldError {
        FieldError {
            path: FieldPath::name(name),
            reason: reason.into(),
        }
    }

    /// The same error seen from the section that holds the member as `name`.
    pub fn within(mut self, name: impl Into<Cow<'static, str>>) -> FieldError {
        self.path.prefix([Segment::Name(name.into())]);
        self
    }

    /// The same error seen from the list `name`, whose element `index` holds the member.
    pub fn in_list(mut self, name: impl Into<Cow<'static, str>>, index: usize) -> FieldError {
        self.path
            .prefix([Segment::Name(name.into()), Segment::Index(index)]);
        self
    }
}

/// Prefixing on a `Result`, so a caller writes `check()?` with its section's name.
pub trait Within<T> {
    /// See [`FieldError::within`].
    fn within(self, name: &'static str) -> Result<T, FieldError>;
    /// See [`FieldError::in_list`].
    fn in_list(self, name: &'static str, index: usize) -> Result<T, FieldError>;
}

impl<T> Within<T> for Result<T, FieldError> {
    fn within(self, name: &'static str) -> Result<T, FieldError> {
        self.map_err(|e| e.within(name))
    }
    fn in_list(self, name: &'static str, index: usize) -> Result<T, FieldError> {
        self.map_err(|e| e.in_list(name, index))
    }
}

/// `v` must be a finite number.
pub fn finite(name: impl Into<Cow<'static, str>>, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(FieldError::new(
            name,
            format!("must be a finite number, got {v}"),
        ))
    }
}

/// `v` must be finite and above 0.
pub fn positive(name: impl Into<Cow<'static, str>>, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(FieldError::new(
            name,
            format!("must be a positive finite number, got {v}"),
        ))
    }
}

/// `v` must be finite and at least 0.
pub fn non_negative(name: impl Into<Cow<'static, str>>, v: f64) -> Result<f64, FieldError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(FieldError::new(
            name,
            format!("must be a non-negative finite number, got {v}"),
        ))
    }
}

/// `v` must be finite and within `range`; `what` says the range in the message's words
/// (e.g. "(0, 300) Hz").
pub fn in_range(
    name: impl Into<Cow<'static, str>>,
    v: f64,
    range: impl std::ops::RangeBounds<f64>,
    what: &str,
) -> Result<f64, FieldError> {
    if v.is_finite() && range.contains(&v) {
        Ok(v)
    } else {
        Err(FieldError::new(name, format!("must be in {what}, got {v}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_grow_outward_with_names_and_indices() {
        let e = FieldError::new("resistance_factor", "must be at least 1")
            .in_list("bar_faults", 0)
            .within("motor");
        assert_eq!(e.path.to_string(), "motor.bar_faults[0].resistance_factor");
        assert_eq!(e.path.head(), Some("motor"));
        assert_eq!(
            e.to_string(),
            "motor.bar_faults[0].resistance_factor: must be at least 1"
        );
        let e = FieldError::new("x_ring", "too large").within("gear");
        assert_eq!(e.path.to_string(), "gear.x_ring");
        let e = FieldError::new("level", "too deep")
            .within("crack")
            .in_list("scenarios", 3);
        assert_eq!(e.path.to_string(), "scenarios[3].crack.level");
        assert_eq!(
            e.path.segments(),
            &[
                Segment::Name("scenarios".into()),
                Segment::Index(3),
                Segment::Name("crack".into()),
                Segment::Name("level".into()),
            ]
        );
    }

    #[test]
    fn results_prefix_only_their_errors() {
        let ok: Result<u8, FieldError> = Ok(1);
        assert_eq!(ok.within("gear"), Ok(1));
        let bad: Result<u8, FieldError> = Err(FieldError::new("module_m", "negative"));
        assert_eq!(
            bad.within("gear").unwrap_err().path.to_string(),
            "gear.module_m"
        );
    }

    #[test]
    fn checks_accept_their_range_and_name_the_member_otherwise() {
        assert_eq!(positive("a", 2.0), Ok(2.0));
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(positive("a", v).unwrap_err().path.to_string(), "a");
        }
        assert_eq!(non_negative("b", 0.0), Ok(0.0));
        assert!(non_negative("b", -1e-300).is_err());
        assert!(finite("c", f64::NEG_INFINITY).is_err());
        assert_eq!(finite("c", -3.0), Ok(-3.0));
        assert_eq!(in_range("d", 5.0, 0.0..=5.0, "[0, 5]"), Ok(5.0));
        let e = in_range("d", 5.0, 0.0..5.0, "[0, 5)").unwrap_err();
        assert_eq!(e.to_string(), "d: must be in [0, 5), got 5");
        assert!(in_range("d", f64::NAN, .., "R").is_err());
    }
}
