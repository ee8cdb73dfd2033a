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
