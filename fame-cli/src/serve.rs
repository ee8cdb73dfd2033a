//! `fame serve`: the design gallery of a run over HTTP on 127.0.0.1, with `POST
//! /api/evolve`, which records the user's picks as the next parents, evolves the next
//! generation and rewrites the gallery (the page then reloads and shows it); `GET
//! /api/progress`, how far that generation is; and `POST /api/cancel`, which stops it and
//! leaves the run as it was.
//!
//! The server binds the loopback interface only. `/api/evolve` accepts only
//! `Content-Type: application/json` (which a page of another site cannot send without the
//! browser asking first) and refuses requests whose `Origin` is not this server.

use std::io::Write;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use axum::Router;
use axum::extract::State;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use clap::Args;
use fame_evolve::run::Run;
use fame_evolve::{Control, EvolveError};
use fame_func::KnowledgeBase;
use tower_http::services::ServeDir;

use crate::evolve::{Selection, StepOptions};
use crate::render::View;
use crate::{CliError, CliResult};

/// Arguments of `fame serve`.
#[derive(Args, Debug)]
pub(crate) struct ServeArgs {
    /// The run directory (holding `run.json`).
    #[arg(value_name = "RUN")]
    run: PathBuf,
    /// The port on 127.0.0.1 (0: any free port; the address is printed).
    #[arg(long, default_value_t = 8765)]
    port: u16,
    /// The knowledge base (default: the one built into fame-func, trained on the shipped
    /// library).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Accepted when the run was created with `fame evolve --simplified`: a served run keeps
    /// the matching its `run.json` records, and this flag is refused for a beam-search run.
    #[arg(long)]
    simplified: bool,
}

/// What the handlers share.
struct Served {
    run: PathBuf,
    kb: KnowledgeBase,
    options: StepOptions,
    /// Held while a generation evolves: one at a time.
    busy: Mutex<()>,
    /// The generation evolving now (its index) and its control.
    current: Mutex<Option<(usize, Arc<Control>)>>,
    /// `http://127.0.0.1:<port>`, the only origin allowed to POST.
    origin: String,
}

/// A plain-text response.
fn text(status: StatusCode, message: String) -> Response {
    (
        status,
        [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
        message,
    )
        .into_response()
}

/// The refusal of a POST that is not JSON or comes from another origin, if it is one.
fn refuse(served: &Served, headers: &HeaderMap, what: &str) -> Option<Response> {
    let json_body = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if !json_body {
        return Some(text(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            format!("send {what} as Content-Type: application/json"),
        ));
    }
    if let Some(origin) = headers.get(header::ORIGIN).and_then(|v| v.to_str().ok()) {
        let local =
            origin == served.origin || origin == served.origin.replace("127.0.0.1", "localhost");
        if !local {
            return Some(text(
                StatusCode::FORBIDDEN,
                format!("requests from {origin} are not accepted"),
            ));
        }
    }
    None
}

/// `GET /api/progress`: `{"evolving": false}`, or the evolving generation's index, stage
/// (`planning`, `crossovers`, `scoring`, `done`: writing), items done and in all, and
/// whether it was cancelled.
async fn progress(State(served): State<Arc<Served>>) -> Response {
    let current = served
        .current
        .lock()
        .map(|c| c.clone())
        .unwrap_or_else(|poisoned| poisoned.into_inner().clone());
    let body = match current {
        None => serde_json::json!({ "evolving": false }),
        Some((generation, control)) => {
            let p = control.progress();
            serde_json::json!({
                "evolving": true,
                "generation": generation,
                "stage": p.stage,
                "done": p.done,
                "total": p.total,
                "cancelled": p.cancelled,
            })
        }
    };
    (
        StatusCode::OK,
        [(header::CONTENT_TYPE, "application/json")],
        body.to_string(),
    )
        .into_response()
}

/// `POST /api/cancel` (a JSON body, `{}`): stops the evolving generation at its next check;
/// its `/api/evolve` then answers `{"cancelled": true, ...}` and the run stays as it was.
async fn cancel(State(served): State<Arc<Served>>, headers: HeaderMap) -> Response {
    if let Some(refused) = refuse(&served, &headers, "the request") {
        return refused;
    }
    let current = served
        .current
        .lock()
        .map(|c| c.clone())
        .unwrap_or_else(|poisoned| poisoned.into_inner().clone());
    match current {
        Some((generation, control)) => {
            control.cancel();
            eprintln!("cancelling generation {generation}");
            (
                StatusCode::OK,
                [(header::CONTENT_TYPE, "application/json")],
                serde_json::json!({ "cancelling": generation }).to_string(),
            )
                .into_response()
        }
        None => text(StatusCode::CONFLICT, "no generation is evolving".to_owned()),
    }
}

/// `POST /api/evolve`: the body is a `fame-selection/1` JSON object.
async fn evolve(State(served): State<Arc<Served>>, headers: HeaderMap, body: String) -> Response {
    if let Some(refused) = refuse(&served, &headers, "the selection") {
        return refused;
    }
    let worker = Arc::clone(&served);
    let outcome = tokio::task::spawn_blocking(move || evolve_next(&worker, &body)).await;
    match outcome {
        Ok(Ok(summary)) => (
            StatusCode::OK,
            [(header::CONTENT_TYPE, "application/json")],
            summary,
        )
            .into_response(),
        Ok(Err((status, message))) => text(status, message),
        Err(_) => text(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal error: the evolution panicked (please report this)".to_owned(),
        ),
    }
}

/// Records the picks, evolves one generation and rewrites the gallery. Returns the
/// generation's summary as JSON.
fn evolve_next(served: &Served, body: &str) -> Result<String, (StatusCode, String)> {
    let Ok(_guard) = served.busy.try_lock() else {
        return Err((
            StatusCode::CONFLICT,
            "a generation is already evolving; wait for it".to_owned(),
        ));
    };
    let bad = |e: anyhow::Error| (StatusCode::BAD_REQUEST, format!("{e:#}"));
    let selection = Selection::parse(body, "the selection").map_err(bad)?;
    let mut run = Run::open(&served.run).map_err(|e| bad(e.into()))?;
    // What run.json held before the picks were recorded: a cancelled generation puts it back.
    let record_file = served.run.join("run.json");
    let before = std::fs::read(&record_file).map_err(|e| {
        (
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("{}: {e}", record_file.display()),
        )
    })?;
    if let Some(name) = &selection.run {
        let actual = std::fs::canonicalize(&served.run)
            .ok()
            .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()));
        if actual.as_deref().is_some_and(|a| a != name) {
            return Err(bad(anyhow::anyhow!(
                "the selection: run: picks for {name:?}, but this server shows {:?}",
                actual.unwrap_or_default()
            )));
        }
    }
    selection.apply(&mut run, "the selection").map_err(bad)?;
    let next = run.record().generations.len() + 1;
    if let Some(labels) = &selection.labels {
        let mut settings = run.record().config.settings();
        if settings.user_labels != *labels {
            settings.user_labels = labels.clone();
            run.set_settings(settings)
                .map_err(|e| bad(anyhow::anyhow!("the selection: labels: {e}")))?;
        }
    }
    run.extend_to(next);
    eprintln!(
        "evolving generation {next} from picks {:?}, labels {:?}",
        selection.selected,
        run.record()
            .config
            .user_labels
            .iter()
            .map(|l| l.as_str())
            .collect::<Vec<_>>()
    );
    let control = Arc::new(Control::new());
    set_current(served, Some((next, Arc::clone(&control))));
    let outcome = crate::evolve::step(&mut run, &served.kb, &served.options, true, &control);
    set_current(served, None);
    let cancelled = |e: &anyhow::Error| {
        e.chain()
            .any(|c| matches!(c.downcast_ref(), Some(EvolveError::Cancelled)))
    };
    let summary = match outcome {
        Ok(summary) => summary,
        Err(CliError::User(e) | CliError::Internal(e)) if cancelled(&e) => {
            fame_geom::io::write_atomic(&record_file, &before)
                .map_err(|e| (StatusCode::INTERNAL_SERVER_ERROR, format!("{e:#}")))?;
            eprintln!("generation {next} cancelled; the run is as it was");
            return Ok(serde_json::json!({ "cancelled": true, "index": next }).to_string());
        }
        Err(CliError::User(e)) => return Err(bad(e)),
        Err(CliError::Internal(e)) => {
            return Err((StatusCode::INTERNAL_SERVER_ERROR, format!("{e:#}")));
        }
    };
    crate::gallery::write_gallery(&served.run, &View::default(), false, true, &served.kb).map_err(
        |e| {
            let (CliError::User(e) | CliError::Internal(e)) = e;
            (StatusCode::INTERNAL_SERVER_ERROR, format!("{e:#}"))
        },
    )?;
    eprintln!(
        "generation {next}: {} offspring; the page shows it",
        summary.offspring
    );
    serde_json::to_string(&summary).map_err(|e| (StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))
}

/// Records the generation evolving now (`None` when none is).
fn set_current(served: &Served, current: Option<(usize, Arc<Control>)>) {
    match served.current.lock() {
        Ok(mut slot) => *slot = current,
        Err(poisoned) => *poisoned.into_inner() = current,
    }
}

/// Runs `fame serve` (until the process is stopped).
pub(crate) fn run(args: &ServeArgs, json: bool) -> CliResult {
    // Check the run and the model, and bring the gallery up to date, before listening.
    let options = {
        let run = Run::open(&args.run)?;
        if args.simplified && !run.record().config.simplified {
            return Err(anyhow::anyhow!(
                "--simplified: {} was created with the reverse beam search, and a served run keeps its own matching (drop --simplified)",
                args.run.join("run.json").display()
            )
            .into());
        }
        StepOptions::of(&run)
    };
    let (kb, _) = crate::evolve::knowledge_base(args.model.as_deref())?;
    crate::gallery::write_gallery(&args.run, &View::default(), false, json, &kb)?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build()
        .map_err(|e| CliError::Internal(e.into()))?;
    runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind(("127.0.0.1", args.port))
            .await
            .with_context(|| format!("--port: cannot listen on 127.0.0.1:{}", args.port))?;
        let address = listener
            .local_addr()
            .map_err(|e| CliError::Internal(e.into()))?;
        let origin = format!("http://{address}");
        let served = Arc::new(Served {
            run: args.run.clone(),
            kb,
            options,
            busy: Mutex::new(()),
            current: Mutex::new(None),
            origin: origin.clone(),
        });
        let app = Router::new()
            .route("/api/evolve", post(evolve))
            .route("/api/progress", get(progress))
            .route("/api/cancel", post(cancel))
            .fallback_service(ServeDir::new(&args.run))
            .layer(axum::middleware::map_response(
                |mut response: Response| async move {
                    // The page changes after each generation: always revalidate.
                    response
                        .headers_mut()
                        .insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
                    response
                },
            ))
            .with_state(served);
        if json {
            println!("{}", serde_json::json!({ "url": format!("{origin}/") }));
        } else {
            println!(
                "serving {} at {origin}/ (open it in a browser; Ctrl-C stops)",
                args.run.display()
            );
        }
        let _ = std::io::stdout().flush();
        axum::serve(listener, app)
            .await
            .map_err(|e| CliError::Internal(e.into()))
    })
}
