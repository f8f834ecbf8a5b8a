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
