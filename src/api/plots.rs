//! SVG plots served by the API (drawn by [`crate::plot`], off the async threads):
//! `GET /v1/assets/{asset}/records/{id}/plot.svg`, `GET /v1/mesh-stiffness.svg`,
//! `GET /v1/simulations/{id}/plot.svg` (the trend's is in [`super::trend`]).

use axum::extract::{Path, Query, RawQuery, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::Value;

use crate::field_error::FieldError;
use crate::gear::crack::ToothCrack;
use crate::gear::geometry::GearParams;
use crate::gear::mesh_stiffness_report::report;
use crate::ingest::{read_columns, ReadOptions};
use crate::plot::figures::{
    mesh_stiffness_figure, record_figure, series_figure, RecordFigure, RecordFigureOptions,
};
use crate::plot::PlotError;

use super::mesh_stiffness::{mesh_input_refused, parse_request, MeshStiffnessQuery};
use super::problem::Problem;
use super::simulations::succeeded_simulation;
use super::state::AppState;

/// An SVG answer from a rendering run on the blocking pool.
pub fn svg_response(
    drawn: Result<Result<String, PlotError>, tokio::task::JoinError>,
) -> Result<Response, Problem> {
    match drawn.map_err(Problem::internal)? {
        Ok(svg) => Ok((
            [
                (header::CONTENT_TYPE, "image/svg+xml"),
                (header::CACHE_CONTROL, "no-cache"),
            ],
            svg,
        )
            .into_response()),
        Err(PlotError::Empty(why)) => Err(Problem::conflict(why)),
        Err(e) => Err(Problem::internal(e)),
    }
}

/// Parameters of a record's plot.
#[derive(Debug, Clone, PartialEq)]
struct RecordPlotQuery {
    kind: RecordFigure,
    channel: Option<String>,
    log: bool,
    x_max: Option<f64>,
}

fn parse_record_query(raw: &str) -> Result<RecordPlotQuery, Problem> {
    let pairs: Vec<(String, String)> = serde_urlencoded::from_str(raw)
        .map_err(|e| Problem::bad_request(format!("malformed query string: {e}")))?;
    let mut q = RecordPlotQuery {
        kind: RecordFigure::Amplitude,
        channel: None,
        log: false,
        x_max: None,
    };
    for (k, v) in pairs {
        let bad = |m: String| Problem::bad_request(m).field(k.clone());
        match k.as_str() {
            "kind" => {
                q.kind = RecordFigure::parse(&v).ok_or_else(|| {
                    bad(format!(
                        "kind must be waveforms, amplitude, order, psd or speed, got {v:?}"
                    ))
                })?
            }
            "channel" => q.channel = Some(v),
            "log" => {
                q.log = match v.as_str() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(bad(format!("log must be true or false, got {v:?}"))),
                }
            }
            "max_x" => {
                q.x_max = Some(
                    v.parse::<f64>()
                        .ok()
                        .filter(|x| *x > 0.0 && x.is_finite())
                        .ok_or_else(|| {
                            bad(format!(
                                "max_x must be a positive number (Hz or order), got {v:?}"
                            ))
                        })?,
                )
            }
            other => return Err(bad(format!("unknown parameter {other:?}"))),
        }
    }
    Ok(q)
}

/// `GET /v1/assets/{asset}/records/{id}/plot.svg?kind=waveforms|amplitude|order|psd|speed`.
pub async fn record_plot(
    State(state): State<AppState>,
    Path((asset, id)): Path<(String, String)>,
    RawQuery(raw): RawQuery,
) -> Result<Response, Problem> {
    let q = parse_record_query(raw.as_deref().unwrap_or(""))?;
    let r = super::records::load_record(&state, &asset, &id).await?;
    let (channel, path) = super::records::spectra_of(&r, q.channel.as_deref())?;
    let text = super::records::read_shared(&state, path).await?;
    let title = format!(
        "{asset} · {} · {}: {}",
        r.label.as_deref().unwrap_or(&r.id),
        channel.channel,
        q.kind.name()
    );
    let report = channel.report.clone();
    let opts = RecordFigureOptions {
        title,
        log: q.log,
        x_max: q.x_max,
    };
    svg_response(
        tokio::task::spawn_blocking(move || {
            let data: Value = serde_json::from_slice(&text)
                .map_err(|e| PlotError::Drawing(format!("the stored spectra: {e}")))?;
            record_figure(q.kind, &report, &data, &opts)
        })
        .await,
    )
}

/// `GET /v1/mesh-stiffness.svg`: the healthy curve and, with a crack, the cracked one.
pub async fn mesh_stiffness_plot(
    State(_state): State<AppState>,
    q: Result<Query<MeshStiffnessQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(q) = q.map_err(|e| Problem::bad_request(e.body_text()))?;
    let (pair, crack, points) = parse_request(&q)?;
    let drawn = tokio::task::spawn_blocking(move || {
        let params = GearParams::default();
        let healthy = report(
            &params,
            pair,
            &ToothCrack {
                level: 0.0,
                ..crack.clone()
            },
            points,
        );
        let cracked = (crack.level > 0.0).then(|| report(&params, pair, &crack, points));
        (healthy, cracked, crack.level)
    })
    .await
    .map_err(Problem::internal)?;
    let refused = |e: FieldError| mesh_input_refused(&e);
    let healthy = drawn.0.map_err(refused)?;
    let cracked = drawn.1.transpose().map_err(refused)?;
    let level = drawn.2;
    svg_response(
        tokio::task::spawn_blocking(move || {
            mesh_stiffness_figure(&healthy, cracked.as_ref().map(|c| (c, level)))
        })
        .await,
    )
}

/// Parameters of a simulation's plot.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesPlotQuery {
    /// A column of the series (default `f_sp1`, the faulty planet's sun-planet mesh force).
    column: Option<String>,
    /// First time drawn (s).
    from_s: Option<f64>,
    /// Last time drawn (s).
    to_s: Option<f64>,
}

/// `GET /v1/simulations/{id}/plot.svg?column=f_sp1`.
pub async fn simulation_plot(
    State(state): State<AppState>,
    Path(id): Path<String>,
    q: Result<Query<SeriesPlotQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Problem> {
    let Query(q) = q.map_err(|e| Problem::bad_request(e.body_text()))?;
    let input = succeeded_simulation(&state, &id).await?;
    let result: Value = state
        .store
        .job_result(&id)
        .await?
        .and_then(|r| serde_json::from_str(&r).ok())
        .unwrap_or(Value::Null);
    let column = q.column.clone().unwrap_or_else(|| "f_sp1".into());
    let columns = result["simulation"]["series"]["columns"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let Some(unit) = columns
        .iter()
        .find(|c| c["name"] == column.as_str())
        .map(|c| c["unit"].as_str().unwrap_or("").to_string())
    else {
        let names: Vec<&str> = columns.iter().filter_map(|c| c["name"].as_str()).collect();
        return Err(Problem::not_found(format!(
            "the series has no column {column:?}; it has {}",
            names.join(", ")
        ))
        .field("column"));
    };
    let (from, to) = (
        q.from_s.unwrap_or(f64::NEG_INFINITY),
        q.to_s.unwrap_or(f64::INFINITY),
    );
    if from.is_nan() || to.is_nan() || from > to {
        return Err(Problem::bad_request("from_s must not be after to_s").field("from_s"));
    }
    let title = format!(
        "simulation {} ({}): {column}",
        input.scenario.name,
        &id[..8.min(id.len())]
    );
    let copy = super::simulations::series_copy(&state, &id, &input.upload_path).await?;
    svg_response(
        tokio::task::spawn_blocking(move || {
            let table = read_columns(
                copy.path(),
                "series",
                &["time", &column],
                &ReadOptions::default(),
                &|| false,
            )
            .map_err(|e| PlotError::Drawing(e.to_string()))?;
            let (t, v) = (&table.columns[0].values, &table.columns[1].values);
            let (t, v): (Vec<f64>, Vec<f64>) = t
                .iter()
                .zip(v)
                .filter(|(t, _)| **t >= from && **t <= to)
                .map(|(t, v)| (*t, *v))
                .unzip();
            series_figure(&title, t, &column, &unit, v)
        })
        .await,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_plot_queries() {
        let q = parse_record_query("kind=order&channel=a2&log=true&max_x=200").unwrap();
        assert_eq!(q.kind, RecordFigure::Order);
        assert_eq!(
            (q.channel.as_deref(), q.log, q.x_max),
            (Some("a2"), true, Some(200.0))
        );
        assert_eq!(
            parse_record_query("").unwrap().kind,
            RecordFigure::Amplitude
        );
        for (raw, field) in [
            ("kind=bode", "kind"),
            ("log=maybe", "log"),
            ("max_x=-1", "max_x"),
            ("x=1", "x"),
        ] {
            assert_eq!(
                parse_record_query(raw).unwrap_err().field.as_deref(),
                Some(field)
            );
        }
    }
}
