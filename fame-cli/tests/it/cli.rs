//! The `fame` command's behaviour: exit codes, errors, outputs.

#[test]
fn demo_evolves_a_run_with_its_gallery() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("demo");
    let args = [
        "demo",
        "--out",
        dir.to_str().unwrap(),
        "--generations",
        "1",
        "--max-offspring",
        "200",
    ];
    let (code, stdout, stderr) = crate::fame(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("generation 1:"), "{stdout}");
    // The libraries' warnings reach the user: 200 offspring is below the crossovers' count.
    assert!(
        stderr.contains("WARN") && stderr.contains("offspring capped"),
        "{stderr}"
    );
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let offspring = record["generations"][0]["offspring"].as_array().unwrap();
    assert!(!offspring.is_empty());
    for row in offspring {
        let shape = fame_geom::io::read_glb(&dir.join(row["file"].as_str().unwrap())).unwrap();
        assert_eq!(
            shape.aabb().min.z,
            0.0,
            "{}: rests on the ground",
            shape.name
        );
        let plausibility = row["plausibility"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&plausibility), "{plausibility}");
    }
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(
        page.contains("gen-001/0000"),
        "the gallery shows the best offspring"
    );
    // A second run replaces the first one in its own folder.
    let (code, _, stderr) = crate::fame(&args);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn demo_refuses_a_folder_it_did_not_write() {
    let out = tempfile::tempdir().unwrap();
    std::fs::write(out.path().join("precious.txt"), b"mine").unwrap();
    let (code, _, stderr) = crate::fame(&[
        "demo",
        "--out",
        out.path().to_str().unwrap(),
        "--generations",
        "1",
    ]);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("was not written by `fame demo`"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(out.path().join("precious.txt")).unwrap(),
        b"mine"
    );
}

#[test]
fn bad_input_is_a_user_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.glb");
    std::fs::write(&bad, b"glTF\x02\x00\x00\x00garbage").unwrap();
    let (code, _, stderr) = crate::fame(&["info", bad.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("broken.glb"), "{stderr}");
    let (code, _, stderr) =
        crate::fame(&["info", dir.path().join("missing.obj").to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("missing.obj"), "{stderr}");
}

#[test]
fn import_detects_contacts_and_samples() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("stool.obj");
    // A seat on one leg: two boxes touching face to face.
    let mut text = String::new();
    let boxes = [
        ("seat", [0.0, 0.0, 0.4], [0.4, 0.4, 0.45]),
        ("leg", [0.15, 0.15, 0.0], [0.25, 0.25, 0.4]),
    ];
    for (k, (name, a, b)) in boxes.iter().enumerate() {
        text.push_str(&format!("o {name}\n"));
        for i in 0..8 {
            let x = if i & 1 == 0 { a[0] } else { b[0] };
            let y = if i & 2 == 0 { a[1] } else { b[1] };
            let z = if i & 4 == 0 { a[2] } else { b[2] };
            text.push_str(&format!("v {x} {y} {z}\n"));
        }
        let o = k * 8 + 1;
        for f in [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ] {
            text.push_str(&format!(
                "f {} {} {} {}\n",
                o + f[0],
                o + f[1],
                o + f[2],
                o + f[3]
            ));
        }
    }
    std::fs::write(&obj, text).unwrap();
    std::fs::write(
        dir.path().join("stool.fame.json"),
        r#"{"format": "fame-sidecar/1", "categories": ["stool"],
            "parts": [{"name": "seat", "groups": ["seat"], "label": "sitting"},
                      {"name": "leg", "groups": ["leg"], "label": "support"}]}"#,
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = crate::fame(&[
        "import",
        obj.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        report[0]["contacts"], 4,
        "face-to-face contact gives four points: {stdout}"
    );
    let shape = fame_geom::io::read_glb(&out.join("stool.glb")).unwrap();
    assert_eq!(
        shape.parts.iter().map(|p| p.samples.len()).sum::<usize>(),
        2000
    );
    // A second import refuses to overwrite without --force.
    let (code, _, stderr) =
        crate::fame(&["import", obj.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("--force"), "{stderr}");
}

/// The committed default knowledge base is what `fame train` makes from the shipped library,
/// calibrated on the shipped judged set.
#[test]
fn fame_train_reproduces_the_default_knowledge_base() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("kb.json");
    let judged = crate::root().join("data/judged");
    let (code, stdout, stderr) = crate::fame(&[
        "train",
        "-o",
        out.to_str().unwrap(),
        "--judged",
        judged.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("category models"), "{stdout}");
    let committed = std::fs::read(crate::root().join("fame-func/model/default-kb.json")).unwrap();
    assert!(
        std::fs::read(&out).unwrap() == committed,
        "fame-func/model/default-kb.json differs from `fame train`: retrain it"
    );
}
