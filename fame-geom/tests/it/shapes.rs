use fame_geom::testutil;

#[test]
fn fixtures_are_valid() {
    for shape in [
        testutil::cube(),
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
    ] {
        shape.validate().unwrap();
        assert_eq!(shape.aabb().min.z, 0.0, "{} rests on z = 0", shape.name);
    }
}

#[test]
fn sample_fields_must_have_one_value_per_sample() {
    let mut chair = testutil::box_chair();
    fame_geom::sample_surface(&mut chair, 100, 7);
    let n = chair.parts[0].samples.len();
    chair.parts[0]
        .sample_fields
        .insert("chair/0".into(), vec![0.5; n]);
    chair.validate().unwrap();
    chair.parts[0]
        .sample_fields
        .insert("chair/1".into(), vec![0.5; n + 1]);
    let err = chair.validate().unwrap_err().to_string();
    assert!(err.contains("chair/1") && err.contains("seat"), "{err}");
}
