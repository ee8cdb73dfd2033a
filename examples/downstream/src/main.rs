//! Scores shape files (.glb, .obj + sidecar, IKEA .xml, .off + .seg) with fame-func's built-in
//! knowledge base, depending on fame-func alone (`examples/downstream/README.md`).
use fame_func::KnowledgeBase;
use std::{path::Path, process::ExitCode};

fn run(files: &[String]) -> fame_func::Result<()> {
    let kb = KnowledgeBase::default_model()?;
    for file in files {
        let shape = fame_func::load(Path::new(file))?; // contacts and samples added
        let verdict = kb.score(&shape)?;
        let judged = verdict.judged_category();
        let c = judged.map_or("no category", |c| c.category.as_str());
        let (p, m) = (verdict.plausibility, verdict.multi_functionality);
        println!("{file}: plausibility {p:.3} as {c}, multi-functionality {m}");
    }
    Ok(())
}

fn main() -> ExitCode {
    let files: Vec<String> = std::env::args().skip(1).collect();
    let result = match files.is_empty() {
        true => Err("usage: fame-downstream <shape file>...".to_string()),
        false => run(&files).map_err(|e| e.to_string()),
    };
    if let Err(e) = &result {
        eprintln!("fame-downstream: {e}");
    }
    ExitCode::from(u8::from(result.is_err()))
}
