//! `fame check`: whether every part of a shape can do its job where it sits, and what a
//! person sees at a glance ([`fame_func::check`], the tests the evolution applies to every
//! offspring), on any shape file.

use std::path::PathBuf;

use clap::Args;
use fame_func::check::{CheckParams, CheckReport, Finding, Test};
use rayon::prelude::*;
use serde::Serialize;

use crate::CliResult;

/// Arguments of `fame check`.
#[derive(Args, Debug)]
pub(crate) struct CheckArgs {
    /// Shape files (canonical `.glb`, or anything `fame import` reads; those are given
    /// detected contacts and surface samples first).
    #[arg(required = true, value_name = "SHAPE")]
    shapes: Vec<PathBuf>,
    /// The knowledge base whose functional spaces and category cores the tests use (default:
    /// the one built into fame-func).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Run only these tests, comma-separated (`rooted`, `function-in-place`, `key-part`,
    /// `perched`, `clutter`, `interpenetration`).
    #[arg(long, value_delimiter = ',', value_name = "TESTS")]
    only: Option<Vec<String>>,
}

/// One shape's verdict, as `--json` prints it.
#[derive(Serialize, Debug)]
struct ShapeCheck {
    /// The file.
    file: String,
    /// The shape's name.
    name: String,
    /// Whether every test passed.
    passed: bool,
    /// Each test that ran, and whether it passed.
    tests: Vec<TestVerdict>,
    /// Every failure: the test, the parts, the reason, the measured value and its limit.
    findings: Vec<Finding>,
}

/// Whether one test passed.
#[derive(Serialize, Debug)]
struct TestVerdict {
    /// The test.
    test: Test,
    /// Whether it passed.
    passed: bool,
}

/// The tests `--only` names.
fn tests(only: Option<&[String]>) -> anyhow::Result<Vec<Test>> {
    let Some(names) = only else {
        return Ok(Test::ALL.to_vec());
    };
    names
        .iter()
        .map(|name| {
            Test::ALL
                .into_iter()
                .find(|t| t.name() == name.trim())
                .ok_or_else(|| {
                    anyhow::anyhow!(
                        "--only: no test is named {name:?}; the tests are {}",
                        Test::ALL.map(Test::name).join(", ")
                    )
                })
        })
        .collect()
}

/// Runs `fame check`.
pub(crate) fn run(args: &CheckArgs, json: bool) -> CliResult {
    let (kb, _) = crate::evolve::knowledge_base(args.model.as_deref())?;
    let models = fame_func::ModelSet::from(&kb);
    let params = CheckParams::only(tests(args.only.as_deref())?);
    let shapes = args
        .shapes
        .iter()
        .map(|p| fame_func::load(p).map(|s| (p, s)))
        .collect::<fame_func::Result<Vec<_>>>()?;
    let checks: Vec<ShapeCheck> = shapes
        .par_iter()
        .map(|(path, shape)| {
            let report: CheckReport = fame_func::check::check(shape, &models, &params);
            ShapeCheck {
                file: path.display().to_string(),
                name: shape.name.clone(),
                passed: report.passed(),
                tests: report
                    .tests
                    .iter()
                    .map(|&t| TestVerdict {
                        test: t,
                        passed: report.passed_test(t),
                    })
                    .collect(),
                findings: report.findings,
            }
        })
        .collect();
    if json {
        return crate::print_json(&checks);
    }
    for c in &checks {
        if c.passed {
            println!("{}: passed ({} tests)", c.file, c.tests.len());
        } else {
            let failed = c.tests.iter().filter(|t| !t.passed).count();
            println!("{}: failed {failed} of {} tests", c.file, c.tests.len());
            for f in &c.findings {
                println!("  {f}");
            }
        }
    }
    let passed = checks.iter().filter(|c| c.passed).count();
    if checks.len() > 1 {
        println!("{passed} of {} shapes passed", checks.len());
    }
    Ok(())
}
