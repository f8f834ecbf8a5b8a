//! `openapi.yaml` and the router describe the same API: every (method, path) the router
//! serves is in the spec, and every operation of the spec is served. The test-only job route
//! exists only in a server with `MOTORGEAR_TEST_JOBS=1`, and only
//! `tests/openapi-test-jobs.yaml` describes it: the public spec agrees with the router
//! without it, the merged one with it.

mod common;

use std::collections::BTreeSet;

use serde_json::Value;

use common::openapi_docs;

/// The (method, path) operations of a spec, each checked to have responses and an id.
fn operations(spec: &Value) -> BTreeSet<(String, String)> {
    let mut in_spec = BTreeSet::new();
    let paths = spec["paths"].as_object().expect("paths");
    for (path, item) in paths {
        for (m, op) in item.as_object().unwrap() {
            if ["get", "post", "put", "patch", "delete", "head", "options"].contains(&m.as_str()) {
                assert!(op["responses"].is_object(), "{m} {path} has responses");
                assert!(
                    op["operationId"].is_string(),
                    "{m} {path} has an operationId"
                );
                in_spec.insert((m.to_uppercase(), path.clone()));
            }
        }
    }
    in_spec
}

/// Every `$ref` of `doc` (pointers into `spec`) points at a defined component.
fn check_refs(doc: &Value, spec: &Value, name: &str) {
    match doc {
        Value::Object(o) => {
            if let Some(r) = o.get("$ref").and_then(Value::as_str) {
                let target = r
                    .strip_prefix("#/components/")
                    .unwrap_or_else(|| panic!("{name}: $ref {r} outside the components"));
                let (section, component) = target.split_once('/').unwrap();
                assert!(
                    !spec["components"][section][component].is_null(),
                    "{name}: dangling $ref {target}"
                );
            }
            o.values().for_each(|v| check_refs(v, spec, name));
        }
        Value::Array(a) => a.iter().for_each(|v| check_refs(v, spec, name)),
        _ => {}
    }
}

fn agree(spec: &Value, test_jobs: bool, name: &str) {
    assert_eq!(spec["openapi"].as_str(), Some("3.1.0"));
    let in_spec = operations(spec);
    let in_router: BTreeSet<(String, String)> =
        motorgear::api::route_table(test_jobs).into_iter().collect();
    let missing: Vec<_> = in_router.difference(&in_spec).collect();
    let extra: Vec<_> = in_spec.difference(&in_router).collect();
    assert!(missing.is_empty(), "served but not in {name}: {missing:?}");
    assert!(extra.is_empty(), "in {name} but not served: {extra:?}");
    check_refs(spec, spec, name);
}

#[test]
fn spec_and_router_agree() {
    agree(&openapi_docs::public(), false, "openapi.yaml");
    agree(
        &openapi_docs::with_test_jobs(),
        true,
        "openapi.yaml with tests/openapi-test-jobs.yaml",
    );
}

/// The public description says nothing of the test-only job kinds or their route, and the
/// router has that route only with test jobs enabled.
#[test]
fn the_public_spec_does_not_mention_test_jobs() {
    let text = openapi_docs::public_text().to_lowercase();
    for word in [
        "test-sleep",
        "test-panic",
        "testsleepresult",
        "testjob",
        "test-jobs",
        "test job",
        "motorgear_test_jobs",
    ] {
        assert!(!text.contains(word), "openapi.yaml mentions {word:?}");
    }
    let test_route = ("POST".to_string(), "/v1/test-jobs".to_string());
    assert!(!motorgear::api::route_table(false).contains(&test_route));
    assert!(motorgear::api::route_table(true).contains(&test_route));
    // The overlay only adds to the public spec: its paths and schemas are its own, but for
    // the job kinds and the job result it extends.
    let overlay = openapi_docs::test_jobs_overlay();
    let public = openapi_docs::public();
    let new_paths: Vec<&String> = overlay["paths"]
        .as_object()
        .unwrap()
        .keys()
        .filter(|p| public["paths"].get(p.as_str()).is_none())
        .collect();
    assert_eq!(new_paths, ["/v1/test-jobs"]);
}

/// A merge adds keys and list items and never replaces a value.
#[test]
fn the_overlay_merge_only_adds() {
    let mut base = serde_json::json!({"a": {"enum": [1, 2], "b": "x"}});
    openapi_docs::merge(
        &mut base,
        &serde_json::json!({"a": {"enum": [3], "c": true}, "d": null}),
        "",
    );
    assert_eq!(
        base,
        serde_json::json!({"a": {"enum": [1, 2, 3], "b": "x", "c": true}, "d": null})
    );
    let replaced = std::panic::catch_unwind(|| {
        let mut base = serde_json::json!({"a": {"b": "x"}});
        openapi_docs::merge(&mut base, &serde_json::json!({"a": {"b": "y"}}), "");
    });
    assert!(replaced.is_err());
}

/// The upload's query parameters and the `AnalysisOptions` schema list exactly the analysis
/// options the CLI and the server parse (one clap definition serves both).
#[test]
fn analysis_options_in_the_spec_are_the_parsed_ones() {
    use clap::Args;
    let spec = openapi_docs::public();
    let parsed: BTreeSet<String> =
        motorgear::analysis::AnalysisOptions::augment_args(clap::Command::new("analyze"))
            .get_arguments()
            .map(|a| a.get_id().to_string())
            .collect();
    assert!(parsed.contains("period_method") && parsed.contains("signal"));
    let upload = &spec["paths"]["/v1/assets/{asset}/records"]["post"];
    let in_query: BTreeSet<String> = upload["parameters"]
        .as_array()
        .expect("upload parameters")
        .iter()
        .filter_map(|p| p["$ref"].as_str())
        .filter_map(|r| r.strip_prefix("#/components/parameters/opt-"))
        .map(str::to_string)
        .collect();
    // The encoder file comes as a multipart part, never as a parameter.
    let expected: BTreeSet<String> = parsed
        .iter()
        .filter(|p| !["encoder_file"].contains(&p.as_str()))
        .cloned()
        .collect();
    assert_eq!(in_query, expected, "upload query parameters");
    for name in &in_query {
        let param = &spec["components"]["parameters"][format!("opt-{name}").as_str()];
        assert_eq!(param["name"].as_str(), Some(name.as_str()));
        assert_eq!(param["in"].as_str(), Some("query"));
    }
    let properties: BTreeSet<String> = spec["components"]["schemas"]["AnalysisOptions"]
        ["properties"]
        .as_object()
        .expect("AnalysisOptions properties")
        .keys()
        .cloned()
        .collect();
    assert_eq!(properties, expected, "AnalysisOptions schema");
}
