//! A real `nats-server -js` on a free loopback port with a temporary store directory, and
//! `ftc-api worker` processes; each is stopped (killed) on drop.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A running `nats-server -js`.
pub struct Nats {
    /// The client port, chosen by the server at its first start and kept across restarts.
    pub port: u16,
    /// JetStream's file storage; kept across [`Nats::restart`].
    pub store: tempfile::TempDir,
    /// Extra arguments (credentials).
    args: Vec<String>,
    child: Option<Child>,
    pub log: PathBuf,
}

impl Nats {
    pub fn start() -> Self {
        Self::start_with(&[])
    }

    /// With extra server arguments, e.g. `["--user", "u", "--pass", "p"]`.
    pub fn start_with(args: &[&str]) -> Self {
        let store = tempfile::tempdir().expect("a temporary directory");
        let log = store.path().join("nats.log");
        let mut nats = Self { port: 0, store, args: args.iter().map(|a| a.to_string()).collect(), child: None, log };
        nats.spawn();
        nats
    }

    pub fn url(&self) -> String {
        format!("nats://127.0.0.1:{}", self.port)
    }

    /// Starts the server on `self.port` (the first time on a port the server picks itself:
    /// a port picked here and released would be free for another test's listener to take
    /// before the server binds it) and waits until it listens, as its ports file says.
    fn spawn(&mut self) {
        let port = if self.port == 0 { "-1".to_owned() } else { self.port.to_string() };
        let dir = self.store.path().join("js");
        let ports = self.store.path().join("ports");
        std::fs::create_dir_all(&ports).unwrap();
        let mut child = Command::new("nats-server")
            .args([
                "-js",
                "-a",
                "127.0.0.1",
                "-p",
                &port,
                "-sd",
                dir.to_str().unwrap(),
                "-l",
                self.log.to_str().unwrap(),
            ])
            .args(["--ports_file_dir", ports.to_str().unwrap()])
            .args(&self.args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("nats-server is installed (Debian package nats-server; tests/run-all installs it)");
        let file = ports.join(format!("nats-server_{}.ports", child.id()));
        let deadline = Instant::now() + Duration::from_secs(10);
        let url = loop {
            let listed: Option<serde_json::Value> =
                std::fs::read_to_string(&file).ok().and_then(|text| serde_json::from_str(&text).ok());
            if let Some(url) = listed.as_ref().and_then(|ports| ports["nats"][0].as_str()) {
                break url.to_owned();
            }
            if let Some(status) = child.try_wait().unwrap() {
                panic!("nats-server on port {port} ended ({status}):\n{}", self.log());
            }
            assert!(Instant::now() < deadline, "nats-server did not listen within 10 s:\n{}", self.log());
            std::thread::sleep(Duration::from_millis(10));
        };
        self.port = url.rsplit(':').next().and_then(|p| p.parse().ok()).unwrap_or_else(|| panic!("a port in {url}"));
        self.child = Some(child);
    }

    /// Kills the server (SIGKILL).
    pub fn kill(&mut self) {
        if let Some(mut child) = self.child.take() {
            child.kill().ok();
            child.wait().ok();
        }
    }

    /// Starts the server again on the same port with the same store.
    pub fn restart(&mut self) {
        self.kill();
        self.spawn();
    }

    /// The server's log so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Nats {
    fn drop(&mut self) {
        self.kill();
    }
}

/// The `ftc-api` binary.
pub fn ftc_api() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_ftc-api"));
    command.env_remove("FTC_NATS").env("RUST_LOG", "warn");
    command
}

/// The first line an `ftc-api` started with piped standard output writes: `listening on
/// URL` once it serves, or whatever it said before it ended.
pub fn first_line(child: &mut Child) -> String {
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("standard output piped")).read_line(&mut line).expect("reading stdout");
    line
}

/// The base URL of the service `child` once it listens (its first line); a panic that
/// names what it said and how it ended otherwise.
pub fn listening(child: &mut Child) -> String {
    let line = first_line(child);
    match line.trim().strip_prefix("listening on ") {
        Some(base) => base.to_owned(),
        None => panic!("the service did not listen: {line:?} ({:?})", child.try_wait()),
    }
}

/// Starts `ftc-api` with `args` (standard error to `stderr`) and waits until it listens:
/// the process and its base URL.
pub fn serve(args: &[&str], stderr: Stdio) -> (Child, String) {
    let mut child = ftc_api().args(args).stdout(Stdio::piped()).stderr(stderr).spawn().expect("starting ftc-api");
    let base = listening(&mut child);
    (child, base)
}

/// A running `ftc-api worker` process.
pub struct Worker {
    child: Child,
}

impl Worker {
    /// Starts a worker with `threads` threads on `url` and waits until it pulls; when it
    /// ends first, panics with its exit status and what it wrote to standard error.
    pub fn start(url: &str, threads: usize) -> Self {
        let mut child = ftc_api()
            .args(["worker", "--nats", url, "--threads", &threads.to_string()])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting ftc-api worker");
        let stdout = child.stdout.take().unwrap();
        let stderr = child.stderr.take().unwrap();
        let (ready, seen) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if line == "worker ready" {
                    ready.send(()).ok();
                }
            }
        });
        // Standard error is drained all along (a full pipe would stall the worker) and kept.
        let said = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        let log = said.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                let mut log = log.lock().unwrap();
                log.push_str(&line);
                log.push('\n');
            }
        });
        if let Err(e) = seen.recv_timeout(Duration::from_secs(20)) {
            let status = match e {
                std::sync::mpsc::RecvTimeoutError::Disconnected => child.wait().map(|s| s.to_string()),
                std::sync::mpsc::RecvTimeoutError::Timeout => {
                    child.kill().and_then(|_| child.wait()).map(|s| format!("not ready after 20 s ({s})"))
                }
            };
            std::thread::sleep(Duration::from_millis(100)); // the rest of standard error
            panic!("the worker on {url} did not get ready: {status:?}; it said:\n{}", said.lock().unwrap());
        }
        Self { child }
    }

    /// `kill -9`.
    pub fn kill(mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }

    /// SIGTERM, and how it ended and when (see [`terminate`]).
    pub fn terminate(mut self, limit: Duration) -> (std::process::ExitStatus, Duration) {
        terminate(&mut self.child, limit)
    }
}

/// Sends SIGTERM to `child` and waits until it exits: its status and how long it took;
/// panics when it runs on past `limit`.
pub fn terminate(child: &mut Child, limit: Duration) -> (std::process::ExitStatus, Duration) {
    let sent = Instant::now();
    assert!(Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap().success());
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status, sent.elapsed());
        }
        if sent.elapsed() > limit {
            child.kill().ok();
            child.wait().ok();
            panic!("still running {limit:?} after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

/// An `ftc-api` service process (`kill -9`-able, unlike the in-process [`super::Server`]).
pub struct Service {
    child: Child,
    /// A client of it.
    pub server: super::Server,
}

impl Service {
    /// Starts `ftc-api --nats url` with the store in `dir`, and waits until it listens.
    pub fn start(url: &str, dir: &std::path::Path) -> Self {
        let dir = dir.to_str().unwrap();
        let args =
            ["--addr", "127.0.0.1:0", "--data-dir", dir, "--nats", url, "--nats-ack-wait", "2", "--nats-batch", "8"];
        let (child, base) = serve(&args, Stdio::inherit());
        Self { server: super::Server::at(base), child }
    }

    /// `kill -9`.
    pub fn kill(mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }

    /// SIGTERM, and how it ended and when (see [`terminate`]).
    pub fn terminate(mut self, limit: Duration) -> (std::process::ExitStatus, Duration) {
        terminate(&mut self.child, limit)
    }
}

impl Drop for Service {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

/// Runs `command` until it exits (at most `limit`), returning its status, standard output
/// and standard error.
pub fn exits_within(mut command: Command, limit: Duration) -> (std::process::ExitStatus, String, String) {
    let mut child = command.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("starting ftc-api");
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let (mut stdout, mut stderr) = (String::new(), String::new());
            std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut stdout).unwrap();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
            return (status, stdout, stderr);
        }
        if Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!("ftc-api did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
