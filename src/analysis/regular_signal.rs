//! The regular signal of one channel's average, by what the options say of the gearbox:
//! the mesh harmonics of a known mesh order ([`decompose`]), or the dominant orders found in
//! the average of an unknown gearbox ([`find_regular_lines`], [`decompose_lines`]), with the
//! warning and the report entry that say which orders those were.

use crate::diagnostics::regular_lines::{find_regular_lines, RegularLines};
use crate::diagnostics::residual::{decompose, decompose_lines, Decomposition, OrderFilter};

use super::options::AnalysisOptions;
use super::report::{DominantOrder, DominantOrdersReport};

/// The average split into regular, residual and difference signals: around the mesh
/// harmonics when the mesh order is known, around the dominant orders found in the average's
/// order spectrum (returned too) when the gearbox is unknown.
pub fn regular_split(
    opts: &AnalysisOptions,
    average: &[f64],
) -> Result<(Decomposition, Option<RegularLines>), String> {
    match opts.mesh_order_value() {
        Some(mesh_order) => {
            let filter = OrderFilter {
                mesh_order,
                harmonics: opts.harmonics,
                sidebands: opts.sidebands,
                shaft_orders: opts.remove_shaft_orders,
            };
            let dec = decompose(average, &filter).map_err(|e| e.to_string())?;
            Ok((dec, None))
        }
        None => {
            let lines = find_regular_lines(average).map_err(|e| e.to_string())?;
            let dec = decompose_lines(
                average,
                &lines.orders(),
                opts.sidebands,
                opts.remove_shaft_orders,
            )
            .map_err(|e| e.to_string())?;
            Ok((dec, Some(lines)))
        }
    }
}

/// The warning of an unknown gearbox: which orders were taken as its regular signal (the
/// strongest dozen), and how to describe it instead.
pub fn unknown_gearbox_warning(lines: &RegularLines) -> String {
    const SHOWN: usize = 12;
    let mut strongest: Vec<_> = lines.lines.iter().collect();
    strongest.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    let orders: Vec<String> = strongest
        .iter()
        .take(SHOWN)
        .map(|l| l.order.to_string())
        .collect();
    let more = lines.lines.len().saturating_sub(SHOWN);
    let found = match (orders.is_empty(), more) {
        (true, _) => String::from("no order stands out, so nothing was removed"),
        (false, 0) => format!("orders {} (strongest first)", orders.join(", ")),
        (false, m) => format!(
            "orders {} (strongest first) and {m} more",
            orders.join(", ")
        ),
    };
    let capped = if lines.candidates > lines.lines.len() {
        format!(
            " (the {} standing highest of {} above the threshold)",
            lines.lines.len(),
            lines.candidates
        )
    } else {
        String::new()
    };
    format!(
        "the gearbox is unknown: the regular signal is the synchronous orders standing {} dB above the order spectrum's local median: {found}{capped}; describe the gearbox with zs, zp, zr and planets, gearbox=paper, or mesh_order to remove its mesh harmonics instead",
        lines.threshold_db
    )
}

/// The dominant orders an unknown gearbox's regular signal was made of, and how they were
/// found.
pub fn dominant_orders_report(lines: &RegularLines) -> DominantOrdersReport {
    DominantOrdersReport {
        orders: lines
            .lines
            .iter()
            .map(|l| DominantOrder {
                order: l.order,
                amplitude: l.amplitude,
                floor: l.floor,
            })
            .collect(),
        threshold_db: lines.threshold_db,
        floor_half_width: lines.floor_half_width,
        max_orders: lines.max_lines,
        above_threshold: lines.candidates,
    }
}
