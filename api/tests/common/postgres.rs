//! A PostgreSQL cluster of a test's own: `initdb` in a temporary folder, `pg_ctl start` on
//! a free loopback port, stopped (immediately) at the end. As root, the server runs as the
//! `postgres` user (it refuses root). Without PostgreSQL's binaries the tests that need
//! one are skipped with a message, unless `CI` is set: there they must run
//! (`tests/run-all` installs Debian's `postgresql`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Where Debian puts the server's binaries (`/usr/lib/postgresql/<major>/bin`), newest first.
fn binaries() -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir("/usr/lib/postgresql")
        .ok()?
        .filter_map(|entry| Some(entry.ok()?.path().join("bin")))
        .filter(|bin| bin.join("initdb").is_file())
        .collect();
    found.sort();
    found.pop()
}

/// The uid and gid of the `postgres` user.
fn postgres_user() -> (u32, u32) {
    let id = |flag: &str| {
        let out = Command::new("id").args([flag, "postgres"]).output().expect("running id");
        assert!(out.status.success(), "running as root needs the `postgres` user to start PostgreSQL");
        String::from_utf8_lossy(&out.stdout).trim().parse::<u32>().unwrap()
    };
    (id("-u"), id("-g"))
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|out| out.stdout.starts_with(b"0\n"))
}

/// A running cluster; stopped on drop.
pub struct Cluster {
    bin: PathBuf,
    data: PathBuf,
    pub port: u16,
    _dir: tempfile::TempDir,
}

impl Cluster {
    /// Starts a new cluster, or `None` (after saying so) when PostgreSQL is not installed
    /// and `CI` is unset.
    pub fn start() -> Option<Self> {
        let Some(bin) = binaries() else {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set and PostgreSQL's server is not installed (/usr/lib/postgresql/*/bin/initdb): install `postgresql`"
            );
            eprintln!("SKIPPED: PostgreSQL's server is not installed (apt-get install postgresql); set CI to make this a failure");
            return None;
        };
        let dir = tempfile::tempdir().expect("a temporary directory");
        let data = dir.path().join("data");
        std::fs::create_dir(&data).unwrap();
        if is_root() {
            let (uid, gid) = postgres_user();
            std::os::unix::fs::chown(dir.path(), Some(uid), Some(gid)).unwrap();
            std::os::unix::fs::chown(&data, Some(uid), Some(gid)).unwrap();
        }
        let port = free_port();
        let cluster = Self { bin, data, port, _dir: dir };
        cluster.run("initdb", &["-D", &cluster.data(), "-U", "postgres", "--auth=trust", "-E", "UTF8", "--no-sync"]);
        cluster.start_server();
        Some(cluster)
    }

    fn data(&self) -> String {
        self.data.display().to_string()
    }

    /// The server program `name` (run as `postgres` when root).
    fn command(&self, name: &str) -> Command {
        let program = self.bin.join(name);
        let mut command = if is_root() {
            let mut c = Command::new("runuser");
            c.args(["-u", "postgres", "--"]).arg(&program);
            c
        } else {
            Command::new(&program)
        };
        command.current_dir(self.data.parent().unwrap());
        command
    }

    /// Runs the server program `name` with `args`, asserting success.
    fn run(&self, name: &str, args: &[&str]) {
        let out = self.command(name).args(args).output().expect("running PostgreSQL");
        assert!(
            out.status.success(),
            "{name} {args:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }

    fn start_server(&self) {
        let options = format!("-k '' -h 127.0.0.1 -p {} -c fsync=off -c max_connections=200", self.port);
        let log = Path::new(&self.data).join("server.log").display().to_string();
        self.run("pg_ctl", &["-D", &self.data(), "-o", &options, "-l", &log, "-w", "-t", "60", "start"]);
    }

    /// Stops the server at once.
    pub fn stop(&self) {
        self.run("pg_ctl", &["-D", &self.data(), "-m", "immediate", "-w", "stop"]);
    }

    /// Starts the server again after [`Self::stop`].
    pub fn resume(&self) {
        self.start_server();
    }

    /// A new empty database `name` and its URL.
    pub fn database(&self, name: &str) -> String {
        let port = self.port.to_string();
        self.run("createdb", &["-h", "127.0.0.1", "-p", &port, "-U", "postgres", name]);
        self.url(name)
    }

    /// The URL of database `name`.
    pub fn url(&self, name: &str) -> String {
        format!("postgres://postgres@127.0.0.1:{}/{name}", self.port)
    }

    /// Runs `sql` in database `name` (psql).
    pub fn sql(&self, name: &str, sql: &str) {
        let port = self.port.to_string();
        self.run(
            "psql",
            &["-h", "127.0.0.1", "-p", &port, "-U", "postgres", "-d", name, "-v", "ON_ERROR_STOP=1", "-qc", sql],
        );
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        self.command("pg_ctl").args(["-D", &self.data(), "-m", "immediate", "stop"]).output().ok();
    }
}

/// A loopback port free now.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}
