//! `openapi.yaml` and the router describe the same API: every (method, path) the router
//! serves is in the spec, and every operation of the spec is served.

use std::collections::BTreeSet;

#[test]
fn spec_and_router_agree() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml")).unwrap();
    let spec: serde_yaml::Value = serde_yaml::from_str(&text).expect("openapi.yaml parses");
    assert_eq!(spec["openapi"].as_str(), Some("3.1.0"));
    let mut in_spec = BTreeSet::new();
    let paths = spec["paths"].as_mapping().expect("paths");
    for (path, item) in paths {
        let path = path.as_str().unwrap().to_string();
        for (method, op) in item.as_mapping().unwrap() {
            let m = method.as_str().unwrap();
            if ["get", "post", "put", "patch", "delete", "head", "options"].contains(&m) {
                assert!(op["responses"].is_mapping(), "{m} {path} has responses");
                assert!(
                    op["operationId"].is_string(),
                    "{m} {path} has an operationId"
                );
                in_spec.insert((m.to_uppercase(), path.clone()));
            }
        }
    }
    let in_router: BTreeSet<(String, String)> = motorgear::api::route_table().into_iter().collect();
    let missing: Vec<_> = in_router.difference(&in_spec).collect();
    let extra: Vec<_> = in_spec.difference(&in_router).collect();
    assert!(
        missing.is_empty(),
        "served but not in openapi.yaml: {missing:?}"
    );
    assert!(
        extra.is_empty(),
        "in openapi.yaml but not served: {extra:?}"
    );
    // Every $ref points at a defined component.
    let refs: Vec<&str> = text
        .match_indices("$ref: '#/components/")
        .map(|(i, _)| &text[i..])
        .collect();
    for r in refs {
        let target = r
            .trim_start_matches("$ref: '#/components/")
            .split('\'')
            .next()
            .unwrap();
        let (section, name) = target.split_once('/').unwrap();
        assert!(
            !spec["components"][section][name].is_null(),
            "dangling $ref {target}"
        );
    }
}

/// The upload's query parameters and the `AnalysisOptions` schema list exactly the analysis
/// options the CLI and the server parse (one clap definition serves both).
#[test]
fn analysis_options_in_the_spec_are_the_parsed_ones() {
    use clap::Args;
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi.yaml")).unwrap();
    let spec: serde_yaml::Value = serde_yaml::from_str(&text).expect("openapi.yaml parses");
    let parsed: BTreeSet<String> =
        motorgear::analysis::AnalysisOptions::augment_args(clap::Command::new("analyze"))
            .get_arguments()
            .map(|a| a.get_id().to_string())
            .collect();
    assert!(parsed.contains("period_method") && parsed.contains("signal"));
    let upload = &spec["paths"]["/v1/assets/{asset}/records"]["post"];
    let in_query: BTreeSet<String> = upload["parameters"]
        .as_sequence()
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
        .as_mapping()
        .expect("AnalysisOptions properties")
        .keys()
        .map(|k| k.as_str().unwrap().to_string())
        .collect();
    assert_eq!(properties, expected, "AnalysisOptions schema");
}
