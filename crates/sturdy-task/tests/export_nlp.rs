//! `ResolvedTask::export_nlp`: every stage's NLP, with its starting point, as the IPOPT
//! cross-check reads it.

#[test]
fn every_stage_of_the_robust_pipeline_is_exported_with_its_start() {
    let dir = std::env::temp_dir().join(format!("sturdy-export-nlp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut task = sturdy_task::load_task("../../tasks/stand_shift_robust.ron").unwrap();
    task.export_nlp = Some(dir.clone());
    let outcome = sturdy_task::solve_task(&task).unwrap();
    assert!(outcome.converged());
    for stage in outcome.stages.iter().filter(|s| s.name != "metric") {
        let file = dir.join(format!("stand_shift_robust_{}.nlp.json", stage.name));
        let text = std::fs::read_to_string(&file).unwrap();
        let nlp: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            nlp["n"].as_u64(),
            Some(stage.size.variables as u64),
            "{}",
            stage.name
        );
        assert_eq!(nlp["x0"].as_array().unwrap().len(), stage.size.variables);
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}
