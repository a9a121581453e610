//! `lucent preview SCENE`: a live preview in the browser. An HTTP server on loopback
//! ([`server`]) serves its own page, which shows the scene rendering progressively
//! ([`session`]), re-renders when the scene or anything it reads is saved ([`watch`]) and
//! moves the camera with the mouse ([`camera`]).

mod camera;
mod limits;
mod server;
mod session;
mod watch;

use crate::args::PreviewArgs;
use crate::{input, Failure};
use anyhow::Context;
use session::Shared;
use std::io::Write;
use std::time::Duration;

pub fn preview_command(args: PreviewArgs) -> Result<(), Failure> {
    if !args.scene.is_file() {
        return Err(input(anyhow::anyhow!(
            "{}: no such scene file",
            args.scene.display()
        )));
    }
    let shared = Shared::new(args.scene.clone());
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("starting the server's runtime")?;
    let served = runtime.block_on(serve(&args, shared.clone()));
    shared.quit();
    // Streams still open to pages are dropped, not waited for.
    runtime.shutdown_timeout(Duration::from_millis(200));
    served
}

/// Binds, prints the URL (the first line on standard output), starts the render worker and the
/// watcher, and serves until Ctrl-C.
async fn serve(args: &PreviewArgs, shared: std::sync::Arc<Shared>) -> Result<(), Failure> {
    let listener = tokio::net::TcpListener::bind((args.host.as_str(), args.port))
        .await
        .map_err(|e| {
            input(anyhow::anyhow!(
                "cannot listen on {}:{}: {e}",
                args.host,
                args.port
            ))
        })?;
    let address = listener.local_addr().context("the server's address")?;
    let url = format!("http://{address}/");
    let mut stdout = std::io::stdout();
    writeln!(stdout, "{url}")
        .and_then(|()| stdout.flush())
        .context("printing the URL")?;
    let worker = shared.clone();
    std::thread::Builder::new()
        .name("preview-render".into())
        .spawn(move || session::run_worker(worker))
        .context("starting the render thread")?;
    watch::start(shared.clone()).map_err(|e| anyhow::anyhow!(e))?;
    if args.open {
        open_browser(&url);
    }
    let app = server::router(shared, address);
    tokio::select! {
        served = axum::serve(limits::Limited::new(listener), app) => served.context("serving")?,
        _ = tokio::signal::ctrl_c() => eprintln!("preview stopped"),
    }
    Ok(())
}

/// Opens the system browser where there is one; a warning where there is none.
fn open_browser(url: &str) {
    let (program, before): (&str, &[&str]) = if cfg!(target_os = "macos") {
        ("open", &[])
    } else if cfg!(windows) {
        ("cmd", &["/C", "start", ""])
    } else {
        ("xdg-open", &[])
    };
    let started = std::process::Command::new(program)
        .args(before)
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    if let Err(e) = started {
        eprintln!("warning: cannot open a browser ({program}: {e}); open {url}");
    }
}
