//! `flotilla launch --slurm`: a run inside a Slurm allocation (`sbatch`, `salloc`), its
//! processes placed by Slurm's own commands — no SSH, no spawner of ours on the other nodes.
//!
//! ```text
//!  node 1 (the batch step)                       node k
//!  flotilla launch ── embedded router, TCP on node 1's NodeAddr ◄─┬─ flotilla router (step "routers",
//!   ├── flotilla supervisor (local child)                         │   one task per node): linked to
//!   ├── srun … flotilla router   (one step, a task per node) ─────┘   the launcher's router, listening
//!   └── srun … flotilla agent    (one step, a task per agent)         on <socket dir>/<node>/zenoh.sock
//!                                          agent i (SLURM_PROCID + 1) ──► its node's router (Unix socket)
//! ```
//!
//! [`Allocation::from_environment`] reads what Slurm tells a job (`SLURM_JOB_ID`,
//! `SLURM_JOB_NODELIST` expanded by `scontrol show hostnames`, `SLURM_NNODES`, the first node's
//! `NodeAddr` from `scontrol show node`); [`Placement`] is the pure plan: which agent runs on
//! which node (block: `--agents-per-node` M, by default ⌈N/K⌉, agents 1…M on the first node)
//! and the `srun` argument lists of the steps. The agents' step is laid out by Slurm's
//! `arbitrary` distribution from a host file of the plan (`SLURM_HOSTFILE`), so the plan is where
//! they run, exactly, and a restarted agent goes back to its node (`srun -N1 -n1 -w NODE`).
//! Every step shares the allocation's CPUs with the others (`--overlap`); the agents' may put
//! more tasks than CPUs on a node (`--overcommit`: an agent uses a small part of a core).
//!
//! Every node needs the run folder at the same path (a shared filesystem, as a cluster's home
//! or scratch is): the agents read the resolved scenario and their resume files there.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use wire::AgentId;

use crate::error::LaunchError;
use crate::external::shell_word;

/// The variable Slurm names a task's node by.
pub const NODE_NAME_VARIABLE: &str = "SLURMD_NODENAME";

/// The variable Slurm gives a task its 0-based rank in its step by.
pub const TASK_RANK_VARIABLE: &str = "SLURM_PROCID";

/// The file name of a node router's Unix socket, in its node's folder.
const NODE_SOCKET_NAME: &str = "zenoh.sock";

/// The allocation a launch runs in, as Slurm describes it to the job.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Allocation {
    /// `SLURM_JOB_ID`.
    pub job_id: String,
    /// The allocation's nodes, the launcher's (the first) first.
    pub nodes: Vec<String>,
    /// Where the first node is reached from the others: its `NodeAddr`.
    pub first_address: String,
}

/// Runs `scontrol args…`; its standard output.
fn scontrol(args: &[&str]) -> Result<String, LaunchError> {
    let failed = |reason: String| LaunchError::SlurmCommand {
        command: format!("scontrol {}", args.join(" ")),
        reason,
    };
    let output = Command::new("scontrol")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| {
            failed(format!(
                "cannot run it ({e}); is Slurm's scontrol on the PATH?"
            ))
        })?;
    if output.status.success() {
        Ok(String::from_utf8_lossy(&output.stdout).into_owned())
    } else {
        Err(failed(
            String::from_utf8_lossy(&output.stderr).trim().to_owned(),
        ))
    }
}

impl Allocation {
    /// The allocation of the job this process runs in (module doc); a usage error outside one.
    pub fn from_environment() -> Result<Self, LaunchError> {
        let var = |name: &str| {
            std::env::var(name).map_err(|_| {
                LaunchError::Slurm(format!(
                    "{name} is not set: run `flotilla launch --slurm` inside a Slurm allocation (an sbatch script, which `flotilla slurm-script` writes, or salloc)"
                ))
            })
        };
        let job_id = var("SLURM_JOB_ID")?;
        let list = var("SLURM_JOB_NODELIST")?;
        let count = var("SLURM_NNODES")?;
        let nodes: Vec<String> = scontrol(&["show", "hostnames", &list])?
            .split_whitespace()
            .map(str::to_owned)
            .collect();
        if count.trim().parse::<usize>().ok() != Some(nodes.len()) {
            return Err(LaunchError::Slurm(format!(
                "SLURM_NNODES is {count} but SLURM_JOB_NODELIST {list} names {} nodes",
                nodes.len()
            )));
        }
        let first = nodes.first().ok_or_else(|| {
            LaunchError::Slurm(format!("SLURM_JOB_NODELIST {list:?} names no node"))
        })?;
        let record = scontrol(&["show", "node", first, "-o"])?;
        let first_address = field(&record, "NodeAddr").unwrap_or(first).to_owned();
        Ok(Self {
            job_id,
            nodes,
            first_address,
        })
    }

    /// The folder of the node routers' sockets on every node: node-local, private to the run
    /// (`/tmp/flotilla-<job>-<launcher pid>`); each router makes its own `<node>/` in it.
    pub fn socket_dir(&self) -> PathBuf {
        PathBuf::from(format!(
            "/tmp/flotilla-{}-{}",
            self.job_id,
            std::process::id()
        ))
    }
}

/// The value of `key` in a one-line `scontrol show … -o` record (`Key=value` words).
///
/// ```
/// let record = "NodeName=n1 Arch=x86_64 CoresPerSocket=1 NodeAddr=10.0.0.2 NodeHostName=n1";
/// assert_eq!(launch::slurm::field(record, "NodeAddr"), Some("10.0.0.2"));
/// assert_eq!(launch::slurm::field("NodeName=n1 NodeAddr=", "NodeAddr"), None);
/// ```
pub fn field<'a>(record: &'a str, key: &str) -> Option<&'a str> {
    record
        .split_whitespace()
        .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
        .filter(|v| !v.is_empty())
}

/// This node's router socket under `dir`: `<dir>/<SLURMD_NODENAME>/zenoh.sock`, for the node's
/// router to listen on and its agents to connect to.
pub fn node_socket(dir: &Path) -> Result<PathBuf, LaunchError> {
    let node = std::env::var(NODE_NAME_VARIABLE).map_err(|_| {
        LaunchError::Slurm(format!(
            "{NODE_NAME_VARIABLE} is not set: --node-socket-dir is for processes Slurm starts (the steps of `flotilla launch --slurm`)"
        ))
    })?;
    Ok(node_socket_of(dir, &node))
}

/// Node `node`'s router socket under `dir`.
fn node_socket_of(dir: &Path, node: &str) -> PathBuf {
    dir.join(node).join(NODE_SOCKET_NAME)
}

/// The agent id of this Slurm task: `SLURM_PROCID` + 1 (ids are 1…N).
pub fn task_agent_id() -> Result<u32, LaunchError> {
    let rank = std::env::var(TASK_RANK_VARIABLE).map_err(|_| {
        LaunchError::Slurm(format!(
            "{TASK_RANK_VARIABLE} is not set: --slurm-task is for the agents' step of `flotilla launch --slurm`"
        ))
    })?;
    rank.trim()
        .parse::<u32>()
        .ok()
        .and_then(|r| r.checked_add(1))
        .ok_or_else(|| LaunchError::Slurm(format!("{TASK_RANK_VARIABLE}={rank:?} is not a rank")))
}

/// Where each agent runs and the `srun` argument lists of the steps (module doc).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Placement {
    nodes: Vec<String>,
    agents: usize,
    per_node: usize,
}

impl Placement {
    /// `agents` agents on `nodes`, `per_node` on each (default ⌈agents / nodes⌉), in order.
    ///
    /// ```
    /// let nodes: Vec<String> = ["n1", "n2"].map(String::from).to_vec();
    /// let plan = launch::slurm::Placement::new(&nodes, 30, None)?;
    /// assert_eq!(plan.node_of(wire::AgentId::from_index(14)), "n1");
    /// assert_eq!(plan.node_of(wire::AgentId::from_index(15)), "n2");
    /// assert!(launch::slurm::Placement::new(&nodes, 30, Some(10)).is_err());
    /// # Ok::<(), String>(())
    /// ```
    pub fn new(nodes: &[String], agents: usize, per_node: Option<usize>) -> Result<Self, String> {
        if nodes.is_empty() {
            return Err("the allocation has no node".to_owned());
        }
        let per_node = per_node.unwrap_or_else(|| agents.div_ceil(nodes.len()).max(1));
        if per_node == 0 || per_node.saturating_mul(nodes.len()) < agents {
            return Err(format!(
                "--agents-per-node {per_node} on {} nodes holds {} agents, fewer than the scenario's {agents}: ask for more nodes or more agents per node",
                nodes.len(),
                per_node.saturating_mul(nodes.len())
            ));
        }
        Ok(Self {
            nodes: nodes.to_vec(),
            agents,
            per_node,
        })
    }

    /// The node agent `id` runs on.
    pub fn node_of(&self, id: AgentId) -> &str {
        let i = (id.index() / self.per_node).min(self.nodes.len() - 1);
        &self.nodes[i]
    }

    /// Every node of the allocation, the launcher's first.
    pub fn nodes(&self) -> &[String] {
        &self.nodes
    }

    /// The host file of the agents' step (`SLURM_HOSTFILE`): agent i's node on line i.
    pub fn hostfile(&self) -> String {
        AgentId::all(self.agents)
            .map(|id| format!("{}\n", self.node_of(id)))
            .collect()
    }

    /// The step of the routers: one task on every node, `program router router_args…`.
    pub fn router_step(&self, program: &Path, router_args: &[String]) -> Vec<String> {
        let k = self.nodes.len();
        let mut args = step(&[
            format!("--nodes={k}"),
            format!("--ntasks={k}"),
            "--ntasks-per-node=1".to_owned(),
            "--job-name=flotilla-routers".to_owned(),
        ]);
        args.push(program.display().to_string());
        args.push("router".to_owned());
        args.extend_from_slice(router_args);
        args
    }

    /// The step of the agents: task r is agent r + 1, on the node of the plan (the host file,
    /// `--distribution=arbitrary`), `program agent --slurm-task agent_args…`.
    pub fn agent_step(&self, program: &Path, agent_args: &[String]) -> Vec<String> {
        let mut args = step(&[
            format!("--ntasks={}", self.agents),
            "--distribution=arbitrary".to_owned(),
            "--overcommit".to_owned(),
            "--job-name=flotilla-agents".to_owned(),
        ]);
        args.push(program.display().to_string());
        args.extend(["agent".to_owned(), "--slurm-task".to_owned()]);
        args.extend_from_slice(agent_args);
        args
    }

    /// The step of agent `id` restarted, alone on the node it ran on.
    pub fn restart_step(&self, id: AgentId, program: &Path, agent_args: &[String]) -> Vec<String> {
        let mut args = step(&[
            "--nodes=1".to_owned(),
            "--ntasks=1".to_owned(),
            format!("--nodelist={}", self.node_of(id)),
            "--overcommit".to_owned(),
            format!("--job-name=flotilla-agent-{id}"),
        ]);
        args.push(program.display().to_string());
        args.extend(["agent".to_owned(), "--id".to_owned(), id.to_string()]);
        args.extend_from_slice(agent_args);
        args
    }
}

/// What `flotilla slurm-script` writes a batch script for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BatchScript {
    /// The job's name.
    pub name: String,
    /// `--nodes`.
    pub nodes: usize,
    /// `--partition`, if given.
    pub partition: Option<String>,
    /// `--time`, if given (Slurm's forms: `MM`, `HH:MM:SS`, `D-HH` …).
    pub time: Option<String>,
    /// The `flotilla` executable, absolute.
    pub executable: PathBuf,
    /// The scenario file, absolute.
    pub scenario: PathBuf,
    /// The folder the job's output file and the run folder go in, absolute (on a filesystem
    /// every node shares).
    pub folder: PathBuf,
    /// `--agents-per-node`, if given.
    pub agents_per_node: Option<usize>,
}

impl BatchScript {
    /// The script: `#SBATCH` lines, then `flotilla launch SCENARIO --slurm …` with absolute
    /// paths, its run folder `<folder>/runs/<name>-<job id>`.
    ///
    /// ```
    /// let script = launch::slurm::BatchScript {
    ///     name: "six".into(),
    ///     nodes: 2,
    ///     partition: Some("short".into()),
    ///     time: Some("00:10:00".into()),
    ///     executable: "/opt/flotilla".into(),
    ///     scenario: "/home/me/six.toml".into(),
    ///     folder: "/home/me".into(),
    ///     agents_per_node: None,
    /// }
    /// .text();
    /// assert!(script.starts_with("#!/bin/sh\n"));
    /// assert!(script.contains("#SBATCH --nodes=2\n#SBATCH --partition=short\n#SBATCH --time=00:10:00\n"));
    /// assert!(script.contains("exec /opt/flotilla launch /home/me/six.toml --slurm"));
    /// ```
    pub fn text(&self) -> String {
        // The job's name and the run folder's: letters, digits, `-` and `_` only.
        let name: String = self
            .name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '_' {
                    c
                } else {
                    '-'
                }
            })
            .collect();
        let mut lines = vec![
            "#!/bin/sh".to_owned(),
            format!("#SBATCH --job-name=flotilla-{name}"),
            format!("#SBATCH --nodes={}", self.nodes),
        ];
        lines.extend(
            self.partition
                .iter()
                .map(|p| format!("#SBATCH --partition={p}")),
        );
        lines.extend(self.time.iter().map(|t| format!("#SBATCH --time={t}")));
        let folder = self.folder.display().to_string();
        lines.push(format!("#SBATCH --output={folder}/flotilla-{name}-%j.out"));
        lines.push(
            "# The run folder must be on a filesystem every node shares; the launcher runs on the first node.".to_owned(),
        );
        let mut launch = format!(
            "exec {} launch {} --slurm --progress lines --out {}\"/runs/{}-$SLURM_JOB_ID\"",
            shell_word(&self.executable.display().to_string()),
            shell_word(&self.scenario.display().to_string()),
            shell_word(&folder),
            name
        );
        if let Some(m) = self.agents_per_node {
            launch.push_str(&format!(" --agents-per-node {m}"));
        }
        lines.push(launch);
        lines.join("\n") + "\n"
    }
}

/// `srun` with what every step of a run shares and `own`: CPUs shared with the other steps
/// (`--overlap`), one task's end not ending the others (`--kill-on-bad-exit=0`), output lines
/// labelled by task, the launcher's pipe to every task's stdin (`--input=all`: closed, or the
/// launcher gone, every task of a `--exit-with-parent` process ends).
fn step(own: &[String]) -> Vec<String> {
    let mut args = vec![
        "srun".to_owned(),
        "--overlap".to_owned(),
        "--kill-on-bad-exit=0".to_owned(),
        "--label".to_owned(),
        "--input=all".to_owned(),
    ];
    args.extend_from_slice(own);
    args
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nodes(names: &[&str]) -> Vec<String> {
        names.iter().map(|n| (*n).to_owned()).collect()
    }

    #[test]
    fn agents_fill_the_nodes_in_order_and_the_host_file_says_so() {
        let plan = Placement::new(&nodes(&["a", "b", "c"]), 7, None).expect("fits");
        let on: Vec<&str> = AgentId::all(7).map(|id| plan.node_of(id)).collect();
        assert_eq!(on, ["a", "a", "a", "b", "b", "b", "c"]);
        assert_eq!(plan.hostfile(), "a\na\na\nb\nb\nb\nc\n");
        let two = Placement::new(&nodes(&["a", "b", "c"]), 7, Some(5)).expect("fits");
        let on: Vec<&str> = AgentId::all(7).map(|id| two.node_of(id)).collect();
        assert_eq!(on, ["a", "a", "a", "a", "a", "b", "b"]);
    }

    #[test]
    fn a_plan_that_does_not_hold_the_agents_is_refused_naming_the_numbers() {
        let refused = Placement::new(&nodes(&["a", "b"]), 30, Some(14)).expect_err("too few");
        assert!(refused.contains("holds 28 agents"), "{refused}");
        assert!(Placement::new(&[], 3, None).is_err());
        assert!(Placement::new(&nodes(&["a"]), 3, Some(0)).is_err());
    }

    #[test]
    fn the_steps_place_routers_per_node_and_agents_by_the_plan() {
        let plan = Placement::new(&nodes(&["n1", "n2"]), 30, None).expect("fits");
        let program = Path::new("/opt/flotilla");
        let routers = plan.router_step(program, &["--connect".to_owned(), "tcp/x:1".to_owned()]);
        assert_eq!(routers[0], "srun");
        for arg in [
            "--nodes=2",
            "--ntasks=2",
            "--ntasks-per-node=1",
            "--overlap",
        ] {
            assert!(routers.iter().any(|a| a == arg), "{arg}: {routers:?}");
        }
        assert_eq!(
            routers[routers.len() - 4..],
            ["/opt/flotilla", "router", "--connect", "tcp/x:1"]
        );
        let agents = plan.agent_step(program, &[]);
        for arg in [
            "--ntasks=30",
            "--distribution=arbitrary",
            "--overcommit",
            "--slurm-task",
        ] {
            assert!(agents.iter().any(|a| a == arg), "{arg}: {agents:?}");
        }
        let restart = plan.restart_step(AgentId::from_index(20), program, &[]);
        assert!(restart.iter().any(|a| a == "--nodelist=n2"), "{restart:?}");
        assert_eq!(restart[restart.len() - 3..], ["agent", "--id", "21"]);
    }

    #[test]
    fn each_node_has_its_own_socket_under_the_runs_folder() {
        let dir = Path::new("/tmp/flotilla-7-1");
        assert_eq!(
            node_socket_of(dir, "n2"),
            Path::new("/tmp/flotilla-7-1/n2/zenoh.sock")
        );
    }
}
