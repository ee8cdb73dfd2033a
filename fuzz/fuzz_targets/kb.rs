//! The knowledge-base file: parse it, then score a fixture shape with it, as `fame evolve`
//! does with a model given by `--model`.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use fame_func::KnowledgeBase;
use fame_geom::Shape;
use libfuzzer_sys::fuzz_target;

fn shape() -> &'static Shape {
    static SHAPE: OnceLock<Shape> = OnceLock::new();
    SHAPE.get_or_init(fame_geom::testutil::box_chair)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match KnowledgeBase::from_json(text, Path::new("fuzz-kb.json")) {
        Ok(kb) => {
            let _ = kb.scores(shape(), None);
            let _ = kb.scores(shape(), Some(&[0]));
            // The patch predictor, as `fame import` and unlabelled shapes use it.
            let mut unlabelled = shape().clone();
            kb.predict_fields(&mut unlabelled);
            let _ = kb.scores(&unlabelled, None);
            if let Some(m) = kb.models.first() {
                let _ = kb.predict_part_labels(shape(), &m.category);
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz-kb.json"), "{e}"),
    }
});
