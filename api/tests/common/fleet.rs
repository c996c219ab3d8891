//! A real `nats-server -js` on a free loopback port with a temporary store directory, and
//! `ftc-api worker` processes; each is stopped (killed) on drop.

use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A free loopback port (bound, then released for the server to take).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// A running `nats-server -js`.
pub struct Nats {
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
        let mut nats = Self { port: free_port(), store, args: args.iter().map(|a| a.to_string()).collect(), child: None, log };
        nats.spawn();
        nats
    }

    pub fn url(&self) -> String {
        format!("nats://127.0.0.1:{}", self.port)
    }

    fn spawn(&mut self) {
        let port = self.port.to_string();
        let dir = self.store.path().join("js");
        let child = Command::new("nats-server")
            .args(["-js", "-a", "127.0.0.1", "-p", &port, "-sd", dir.to_str().unwrap(), "-l", self.log.to_str().unwrap()])
            .args(&self.args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("nats-server is installed (Debian package nats-server; tests/run-all installs it)");
        self.child = Some(child);
        let deadline = Instant::now() + Duration::from_secs(10);
        while TcpStream::connect(("127.0.0.1", self.port)).is_err() {
            assert!(Instant::now() < deadline, "nats-server did not listen on {}", self.port);
            std::thread::sleep(Duration::from_millis(20));
        }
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

/// A running `ftc-api worker` process.
pub struct Worker {
    child: Child,
}

impl Worker {
    /// Starts a worker with `threads` threads on `url` and waits until it pulls.
    pub fn start(url: &str, threads: usize) -> Self {
        let mut child = ftc_api()
            .args(["worker", "--nats", url, "--threads", &threads.to_string()])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("starting ftc-api worker");
        let stdout = child.stdout.take().unwrap();
        let (ready, seen) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if line == "worker ready" {
                    ready.send(()).ok();
                }
            }
        });
        seen.recv_timeout(Duration::from_secs(20)).expect("the worker got ready");
        Self { child }
    }

    /// `kill -9`.
    pub fn kill(mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.child.kill().ok();
        self.child.wait().ok();
    }
}

/// Runs `command` until it exits (at most `limit`), returning its status and standard error.
pub fn exits_within(mut command: Command, limit: Duration) -> (std::process::ExitStatus, String) {
    let mut child = command.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().expect("starting ftc-api");
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
            return (status, stderr);
        }
        if Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!("ftc-api did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
