//! The names of assets, as they appear in the routes' paths.

use super::problem::Problem;

/// Checks an asset name: 1 to 128 of letters, digits, `.`, `_`, `-`.
pub fn check_asset(asset: &str) -> Result<(), Problem> {
    let ok = !asset.is_empty()
        && asset.len() <= 128
        && asset
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
        && !asset.starts_with('.');
    if ok {
        Ok(())
    } else {
        Err(Problem::bad_request(format!(
            "asset name {asset:?} must be 1 to 128 letters, digits, '.', '_' or '-', not starting with '.'"
        ))
        .field("asset"))
    }
}
