//! A private Slurm cluster for one test: `munged`, `slurmctld` and two `slurmd` nodes (`n1`,
//! `n2`), each daemon of Slurm in a network namespace of its own (and a UTS namespace, for its
//! host name), joined by the test's own veth links ([`launch::netns::Star`], the controller on
//! the hub), configured by a `slurm.conf` of the test's own (`SLURM_CONF`) with every state,
//! spool, pid and log file in the test's folder. [`Cluster`] tears everything down when dropped
//! — `scontrol shutdown`, `munged` ended by its pid, whatever still runs in the namespaces killed,
//! the namespaces and veths deleted — and [`Cluster::shut_down`] checks that nothing was left.
//!
//! Needs root, iproute2, util-linux and Debian's `slurm-wlm` and `munge`: without them the test
//! is skipped, saying why, unless `FLOTILLA_REQUIRE_SLURM=1` (what `.ci/run` sets after
//! installing them), which makes it fail instead.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use launch::netns::{Hub, Star};
use launch::slurm::field;

use crate::support::{RunDir, fresh_dir};

/// The nodes of the cluster.
pub const NODES: [&str; 2] = ["n1", "n2"];

/// How long the cluster may take to come up, or a job to end, before the test fails.
const CLUSTER_GUARD: Duration = Duration::from_secs(60);

/// Tells apart the namespaces of the clusters this process starts.
static CLUSTERS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

/// How often a wait looks again.
const POLL: Duration = Duration::from_millis(100);

/// What the cluster needs on this machine.
const NEEDED: [&str; 10] = [
    "/usr/sbin/munged",
    "/usr/bin/munge",
    "/usr/sbin/slurmctld",
    "/usr/sbin/slurmd",
    "/usr/bin/srun",
    "/usr/bin/sbatch",
    "/usr/bin/scontrol",
    "/usr/bin/nsenter",
    "/usr/bin/unshare",
    "/usr/bin/setpriv",
];

/// A running private cluster (module doc).
pub struct Cluster {
    /// Daemons, stopped (or killed) first.
    daemons: Vec<(String, Child)>,
    munged: Option<Child>,
    star: Option<Star>,
    conf: PathBuf,
    dir: RunDir,
}

/// Whether this process runs as root.
fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status").is_ok_and(|s| {
        s.lines()
            .find(|l| l.starts_with("Uid:"))
            .is_some_and(|l| l.split_whitespace().nth(1) == Some("0"))
    })
}

/// Why the cluster cannot run here, if it cannot.
fn missing() -> Option<String> {
    if !is_root() {
        return Some("a private Slurm cluster needs root (namespaces, munged's user)".to_owned());
    }
    let absent: Vec<&str> = NEEDED
        .iter()
        .copied()
        .filter(|p| !Path::new(p).exists())
        .collect();
    if !absent.is_empty() {
        return Some(format!(
            "not installed: {} (apt-get install slurm-wlm munge)",
            absent.join(", ")
        ));
    }
    if Command::new("ip").arg("-V").output().is_err() {
        return Some("iproute2's `ip` is missing".to_owned());
    }
    None
}

/// Runs `command`, failing the test with its output if it does not succeed.
fn checked(command: &mut Command, what: &str) -> Output {
    let output = command
        .output()
        .unwrap_or_else(|e| panic!("cannot run {what}: {e}"));
    assert!(
        output.status.success(),
        "{what}: {}\n{}{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// Polls `condition` every [`POLL`] until it gives `Ok`, failing after [`CLUSTER_GUARD`] with
/// what was awaited and its last answer.
pub fn wait_until<T>(what: &str, mut condition: impl FnMut() -> Result<T, String>) -> T {
    let started = Instant::now();
    loop {
        match condition() {
            Ok(value) => return value,
            Err(last) => assert!(
                started.elapsed() < CLUSTER_GUARD,
                "waited {CLUSTER_GUARD:?} for {what}; last: {last}"
            ),
        }
        std::thread::sleep(POLL);
    }
}

/// A single-quoted shell word.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}

impl Cluster {
    /// Starts the cluster, or says why it cannot (`None`: the test is skipped; with
    /// `FLOTILLA_REQUIRE_SLURM=1` it fails instead).
    pub fn start(name: &str) -> Option<Self> {
        if let Some(why) = missing() {
            assert!(
                std::env::var("FLOTILLA_REQUIRE_SLURM").as_deref() != Ok("1"),
                "FLOTILLA_REQUIRE_SLURM=1 but {why}"
            );
            eprintln!("skipped: {why}");
            return None;
        }
        let dir = fresh_dir(name);
        std::fs::create_dir_all(&*dir).expect("the cluster's folder");
        let tag = format!(
            "s{:x}{}",
            std::process::id(),
            CLUSTERS.fetch_add(1, std::sync::atomic::Ordering::SeqCst) % 10
        );
        let mut cluster = Self {
            daemons: Vec::new(),
            munged: None,
            star: None,
            conf: dir.join("slurm.conf"),
            dir,
        };
        let spokes: Vec<String> = NODES.iter().map(|n| (*n).to_owned()).collect();
        let star = Star::create(&tag, Hub::Own, &spokes)
            .unwrap_or_else(|e| panic!("the cluster's network namespaces: {e}"));
        let star = cluster.star.insert(star);
        let controller = star.hub_address();
        let addresses: Vec<String> = NODES
            .iter()
            .map(|n| star.address(n).expect("a spoke per node").to_string())
            .collect();
        let hub = star.hub_namespace().expect("the controller's namespace");
        let namespaces: Vec<String> = NODES.iter().map(|n| star.namespace(n)).collect();
        cluster.start_munged();
        let hosts = cluster.dir.join("hosts");
        let mut text = format!("127.0.0.1 localhost\n{controller} ctl\n");
        for (node, address) in NODES.iter().zip(&addresses) {
            text.push_str(&format!("{address} {node}\n"));
        }
        std::fs::write(&hosts, text).expect("hosts");
        cluster.write_conf(&controller.to_string(), &addresses);
        cluster.spawn_daemon("slurmctld", &hub, "ctl", &hosts, "slurmctld -D -i");
        for (node, namespace) in NODES.iter().zip(&namespaces) {
            std::fs::create_dir_all(cluster.dir.join("spool").join(node)).expect("spool");
            let daemon = format!("slurmd-{node}");
            cluster.spawn_daemon(
                &daemon,
                namespace,
                node,
                &hosts,
                &format!("slurmd -D -N {node}"),
            );
        }
        wait_until("both nodes idle in sinfo", || {
            let states = cluster.run(&["sinfo", "-h", "-N", "-o", "%N %t"]);
            let text = String::from_utf8_lossy(&states.stdout).into_owned();
            let idle = NODES
                .iter()
                .all(|n| text.lines().any(|l| l.trim() == format!("{n} idle")));
            if idle {
                Ok(())
            } else {
                Err(format!(
                    "{text:?} {}",
                    String::from_utf8_lossy(&states.stderr)
                ))
            }
        });
        Some(cluster)
    }

    /// The cluster's folder (run folders of the test go in it).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// A command run in the controller's namespace, with the cluster's `SLURM_CONF`: where
    /// `sbatch`, `squeue`, `sinfo` of the test run.
    pub fn command(&self, program: &str) -> Command {
        let hub = self
            .star
            .as_ref()
            .and_then(Star::hub_namespace)
            .expect("the controller's namespace");
        let mut command = Command::new("nsenter");
        command
            .arg(format!("--net=/run/netns/{hub}"))
            .arg(program)
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null());
        command
    }

    /// Runs `args` ([`Cluster::command`]) to its end.
    pub fn run(&self, args: &[&str]) -> Output {
        self.command(args[0])
            .args(&args[1..])
            .output()
            .unwrap_or_else(|e| panic!("cannot run {args:?}: {e}"))
    }

    /// Bytes node `node`'s link has carried so far, both ways (its veth's counters): what
    /// went between its router and the launcher's on another node.
    pub fn link_bytes(&self, node: &str) -> u64 {
        let star = self.star.as_ref().expect("the cluster's namespaces");
        let shown = checked(
            Command::new("ip")
                .args(["-n", &star.namespace(node), "-s", "-j", "link", "show"])
                .arg(launch::netns::AGENT_LINK),
            "ip -s link show",
        );
        let json: serde_json::Value =
            serde_json::from_slice(&shown.stdout).expect("ip -j prints JSON");
        let stats = &json[0]["stats64"];
        ["rx", "tx"]
            .iter()
            .map(|way| stats[way]["bytes"].as_u64().expect("a byte counter"))
            .sum()
    }

    /// `sinfo` as the test prints it.
    pub fn sinfo(&self) -> String {
        String::from_utf8_lossy(&self.run(&["sinfo", "-N", "-l"]).stdout).into_owned()
    }

    /// The jobs in the queue (`squeue -h`).
    pub fn queue(&self) -> String {
        String::from_utf8_lossy(&self.run(&["squeue", "-h"]).stdout)
            .trim()
            .to_owned()
    }

    /// Submits `script` on `nodes` nodes (`sbatch --parsable`, its standard output and error
    /// into those files) and waits until the job has ended; returns the job's id and exit code
    /// (`scontrol show job`'s `ExitCode`).
    pub fn run_job(
        &self,
        script: &Path,
        stdout: &Path,
        stderr: &Path,
        nodes: usize,
    ) -> (String, i32) {
        let submitted = checked(
            self.command("sbatch")
                .arg("--parsable")
                .arg(format!("--nodes={nodes}"))
                .arg(format!("--output={}", stdout.display()))
                .arg(format!("--error={}", stderr.display()))
                .arg(format!("--chdir={}", self.dir.display()))
                .env("FLOTILLA_LOG", "info")
                .arg(script),
            "sbatch",
        );
        let job = String::from_utf8_lossy(&submitted.stdout).trim().to_owned();
        wait_until(&format!("job {job} to end"), || {
            let shown = self.run(&["scontrol", "show", "job", &job, "-o"]);
            let text = String::from_utf8_lossy(&shown.stdout).into_owned();
            let state = field(&text, "JobState").unwrap_or_default();
            match state {
                "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | "" => Err(state.to_owned()),
                _ => Ok(()),
            }
        });
        let shown = self.run(&["scontrol", "show", "job", &job, "-o"]);
        let text = String::from_utf8_lossy(&shown.stdout).into_owned();
        let code = field(&text, "ExitCode")
            .and_then(|c| c.split(':').next()?.parse().ok())
            .unwrap_or(-1);
        (job, code)
    }

    fn start_munged(&mut self) {
        let munge = self.dir.join("munge");
        std::fs::create_dir_all(&munge).expect("munge's folder");
        let key = munge.join("munge.key");
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(
            &mut std::io::Read::take(
                std::fs::File::open("/dev/urandom").expect("/dev/urandom"),
                1024,
            ),
            &mut bytes,
        )
        .expect("random bytes");
        std::fs::write(&key, bytes).expect("the munge key");
        checked(
            Command::new("chown")
                .args(["-R", "munge:munge"])
                .arg(&munge),
            "chown munge",
        );
        checked(
            Command::new("chmod").arg("0400").arg(&key),
            "chmod the munge key",
        );
        checked(
            Command::new("chmod").arg("0711").arg(&munge),
            "chmod munge's folder",
        );
        let socket = munge.join("munge.sock");
        let log = std::fs::File::create(self.dir.join("munged.out")).expect("munged's output");
        let child = Command::new("setpriv")
            .args(["--reuid", "munge", "--regid", "munge", "--init-groups"])
            .arg("/usr/sbin/munged")
            .args(["--foreground", "--force"])
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--pid-file={}", munge.join("munged.pid").display()))
            .arg(format!("--log-file={}", munge.join("munged.log").display()))
            .arg(format!(
                "--seed-file={}",
                munge.join("munged.seed").display()
            ))
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .expect("start munged");
        self.munged = Some(child);
        wait_until("munged to encode a credential", || {
            let encoded = Command::new("munge")
                .arg(format!("--socket={}", socket.display()))
                .arg("-n")
                .output()
                .map_err(|e| e.to_string())?;
            if encoded.status.success() {
                Ok(())
            } else {
                Err(String::from_utf8_lossy(&encoded.stderr).into_owned())
            }
        });
    }

    fn write_conf(&self, controller: &str, addresses: &[String]) {
        let d = self.dir.display();
        let mut conf = format!(
            "ClusterName=flotillatest
SlurmctldHost=ctl({controller})
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={d}/munge/munge.sock
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool/%n
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd-%n.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd-%n.log
ReturnToService=2
SlurmdParameters=config_overrides
"
        );
        for (node, address) in NODES.iter().zip(addresses) {
            conf.push_str(&format!(
                "NodeName={node} NodeHostname={node} NodeAddr={address} CPUs=4 State=UNKNOWN\n"
            ));
        }
        conf.push_str(&format!(
            "PartitionName=test Nodes={} Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:64\n",
            NODES.join(",")
        ));
        std::fs::create_dir_all(self.dir.join("state")).expect("state");
        std::fs::write(&self.conf, conf).expect("slurm.conf");
    }

    /// Starts `daemon` (a shell command) in `namespace`, in a UTS namespace named `host` and a
    /// mount namespace whose `/etc/hosts` is the cluster's.
    fn spawn_daemon(
        &mut self,
        name: &str,
        namespace: &str,
        host: &str,
        hosts: &Path,
        daemon: &str,
    ) {
        let log = std::fs::File::create(self.dir.join(format!("{name}.out"))).expect("a log");
        let child = Command::new("nsenter")
            .arg(format!("--net=/run/netns/{namespace}"))
            .args(["unshare", "--uts", "--mount", "sh", "-c"])
            .arg(format!(
                "mount --bind {} /etc/hosts && hostname {host} && exec {daemon}",
                quoted(hosts)
            ))
            .env("SLURM_CONF", &self.conf)
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("start {name}: {e}"));
        self.daemons.push((name.to_owned(), child));
    }

    /// Stops the cluster and checks that nothing is left: the queue empty before, then no
    /// daemon, no process in any of its namespaces, no namespace.
    pub fn shut_down(mut self) {
        let queue = self.queue();
        assert!(queue.is_empty(), "jobs left in the queue: {queue}");
        let left = self.stop();
        assert!(left.is_empty(), "left behind: {left:?}");
    }

    /// Tears down (module doc); returns what had to be killed or could not be removed.
    fn stop(&mut self) -> Vec<String> {
        let mut left = Vec::new();
        if !self.daemons.is_empty() {
            let _ = self.run(&["scontrol", "shutdown"]);
        }
        for (name, mut child) in self.daemons.drain(..) {
            let started = Instant::now();
            while child.try_wait().ok().flatten().is_none() && started.elapsed() < CLUSTER_GUARD {
                std::thread::sleep(POLL);
            }
            if child.try_wait().ok().flatten().is_none() {
                left.push(format!("{name} (killed)"));
                let _ = child.kill();
                let _ = child.wait();
            }
        }
        if let Some(star) = &self.star {
            let mut namespaces: Vec<String> = NODES.iter().map(|n| star.namespace(n)).collect();
            namespaces.extend(star.hub_namespace());
            for namespace in namespaces {
                let pids = Command::new("ip")
                    .args(["netns", "pids", &namespace])
                    .output()
                    .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
                    .unwrap_or_default();
                for pid in pids.split_whitespace() {
                    left.push(format!("process {pid} in {namespace} (killed)"));
                    let _ = Command::new("kill").args(["-9", pid]).status();
                }
            }
        }
        if let Some(mut munged) = self.munged.take() {
            let _ = Command::new("kill")
                .args(["-TERM", &munged.id().to_string()])
                .status();
            let started = Instant::now();
            while munged.try_wait().ok().flatten().is_none() && started.elapsed() < CLUSTER_GUARD {
                std::thread::sleep(POLL);
            }
            if munged.try_wait().ok().flatten().is_none() {
                left.push("munged (killed)".to_owned());
                let _ = munged.kill();
                let _ = munged.wait();
            }
        }
        if let Some(star) = self.star.take() {
            let names: Vec<String> = NODES.iter().map(|n| star.namespace(n)).collect();
            drop(star);
            let listed = Command::new("ip")
                .args(["netns", "list"])
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
                .unwrap_or_default();
            left.extend(
                names
                    .into_iter()
                    .filter(|n| {
                        listed
                            .lines()
                            .any(|l| l.split_whitespace().next() == Some(n))
                    })
                    .map(|n| format!("namespace {n}")),
            );
        }
        left
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let left = self.stop();
        if !left.is_empty() {
            eprintln!("the cluster's teardown found: {left:?}");
        }
    }
}
