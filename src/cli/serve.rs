//! `aqmaps serve`: serve a data directory (or the sample world) over HTTP
//! until interrupted.

use std::net::IpAddr;
use std::path::PathBuf;

use clap::Args;

use crate::error::{Error, ExitCode};

#[derive(Debug, Args)]
pub(super) struct ServeArgs {
    /// The directory to serve (server layout: maps/, words/, buildings/).
    #[arg(conflicts_with = "sample", required_unless_present = "sample")]
    dir: Option<PathBuf>,
    /// Serve the built-in sample world instead.
    #[arg(long)]
    sample: bool,
    /// Port to listen on; 0 picks a free port and prints it.
    #[arg(long, default_value_t = 80)]
    port: u16,
    /// Address to bind.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
}

pub(super) fn run(a: ServeArgs) -> Result<ExitCode, Error> {
    use crate::serve::{ServeConfig, ServeRoot, Server};
    let root = match a.dir {
        Some(dir) if !a.sample => {
            if !dir.is_dir() {
                return Err(Error::Usage(format!("{} is not a directory", dir.display())));
            }
            ServeRoot::Dir(dir)
        }
        _ => ServeRoot::Sample,
    };
    let what = match &root {
        ServeRoot::Dir(d) => d.display().to_string(),
        ServeRoot::Sample => "the sample world".to_string(),
    };
    let mut cfg = ServeConfig::new(root);
    cfg.bind = a.bind;
    cfg.port = a.port;
    let server = Server::start(cfg)?;
    let addr = server.addr();
    println!("serving {what} on http://{addr}");
    eprintln!("aqmaps: listening on http://{addr} (Ctrl-C to stop)");
    server.wait();
    Ok(ExitCode::Success)
}
