// dac_campaign on a real one-node Slurm cluster on this machine: Debian's munged, slurmctld and
// slurmd, started by the test as its children (as root, on loopback, their own ports, state and
// spool folders) and stopped by it on every path. The campaign submitted with `srun -n 2
// --mpi=pmix` and with `sbatch` of examples/campaigns/campaign.sbatch (the README's script) gives
// the local table row for row, and nothing the cluster started is left running afterwards.
//
// The test process is a child subreaper (prctl PR_SET_CHILD_SUBREAPER): the job steps slurmd
// starts (slurmstepd, which detaches from slurmd) become its children when orphaned, so the test
// sees, and ends, whatever is left.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "campaign_process.h"

namespace dac::experiments {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using testing::Count;
using testing::ExamplePath;
using testing::MpiExec;
using testing::OutputDir;
using testing::ReadFile;
using testing::RunProcess;
using testing::Spawn;
using testing::TableWithoutTiming;
using testing::WriteText;

// The 8 planar runs of the mpirun test: noise, latency and the seed all change the figures.
constexpr const char* kSpec = R"(name: tiny
scenario: planar_unknown
base: {run: {duration: 1.0}}
parameters:
  sensor.noise_sigma: {range: [0.0, 0.002]}
  sensor.latency: {values: [0.0, 0.01, 0.02]}
design: {type: latin_hypercube, points: 4}
seeds: 2
seed: 3
metrics: [min_clearance_m, level_set_rms_engaged, max_abs_torque_nm, first_engage_s]
)";

// `name` on PATH or in the system folders (the daemons live in /usr/sbin); "" if absent.
std::string FindProgram(const std::string& name) {
  std::string path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  path += ":/usr/sbin:/sbin:/usr/bin:/bin";
  std::stringstream s(path);
  for (std::string dir; std::getline(s, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / name;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

// A TCP port on 127.0.0.1 that nothing listens on now (the kernel's pick).
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("bind to 127.0.0.1:0 failed");
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

// This process's children that are still running (not zombies), as "pid command" lines.
std::vector<std::string> LiveChildren() {
  std::vector<std::string> live;
  const pid_t self = ::getpid();
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(entry.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::stringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t parent = 0;
    rest >> state >> parent;
    if (parent != self || state == 'Z' || state == 'X') continue;
    live.push_back(name + " " + stat.substr(stat.find('(') + 1, close - stat.find('(') - 1));
  }
  return live;
}

// Reaps every exited child (the daemons' orphaned job steps included); no popen is open here.
void ReapExited() {
  while (::waitpid(-1, nullptr, WNOHANG) > 0) {
  }
}

// One Slurm cluster of one node, `dac`, with its own munged. Start() brings it up and waits until
// the node is idle; Stop() (also run by the destructor, so on every path out of a test) cancels
// its jobs, ends the daemons (SIGTERM, SIGKILL after 10 s), ends any job step left behind, removes
// its runtime folder and returns what had to be killed or was still running ("" if nothing).
class SlurmCluster {
 public:
  explicit SlurmCluster(fs::path logs) : logs_(std::move(logs)) {}
  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;
  ~SlurmCluster() { Stop(); }

  // Throws std::runtime_error naming the daemon that did not come up, with its log.
  void Start() {
    // Sockets live here: munged's and slurmstepd's (a Unix socket path holds 108 bytes, the build
    // tree's output folders are longer).
    std::string runtime = (fs::temp_directory_path() / "dac_slurm_XXXXXX").string();
    if (::mkdtemp(runtime.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    runtime_ = runtime;
    fs::create_directories(runtime_ / "state");
    fs::create_directories(runtime_ / "spool");
    const fs::path key = runtime_ / "munge.key";
    {
      std::ifstream random("/dev/urandom", std::ios::binary);
      std::string bytes(1024, '\0');
      random.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      WriteText(key, bytes);
      fs::permissions(key, fs::perms::owner_read | fs::perms::owner_write);
    }
    socket_ = runtime_ / "munge.socket";
    pids_.push_back({"munged", Spawn({FindProgram("munged"), "--foreground", "--force",
                                      "--socket=" + socket_.string(), "--key-file=" + key.string(),
                                      "--log-file=" + (logs_ / "munged.log").string(),
                                      "--pid-file=" + (runtime_ / "munged.pid").string(),
                                      "--seed-file=" + (runtime_ / "munged.seed").string()},
                                     logs_ / "munged.out")});
    WaitFor("munged", [&] { return fs::exists(socket_); });

    const passwd* user = ::getpwuid(::getuid());
    const std::string user_name = user != nullptr ? user->pw_name : "root";
    conf_ = logs_ / "slurm.conf";
    std::ostringstream c;
    c << "ClusterName=dactest\n"
      << "SlurmctldHost=localhost(127.0.0.1)\n"
      << "SlurmctldPort=" << FreePort() << "\n"
      << "SlurmdPort=" << FreePort() << "\n"
      << "AuthType=auth/munge\nCredType=cred/munge\n"
      << "AuthInfo=socket=" << socket_.string() << "\n"
      << "SlurmUser=" << user_name << "\nSlurmdUser=" << user_name << "\n"
      << "StateSaveLocation=" << (runtime_ / "state").string() << "\n"
      << "SlurmdSpoolDir=" << (runtime_ / "spool").string() << "\n"
      << "SlurmctldPidFile=" << (runtime_ / "slurmctld.pid").string() << "\n"
      << "SlurmdPidFile=" << (runtime_ / "slurmd.pid").string() << "\n"
      << "SlurmctldLogFile=" << (logs_ / "slurmctld.log").string() << "\n"
      << "SlurmdLogFile=" << (logs_ / "slurmd.log").string()
      << "\n"
      // No cgroups in a container: processes tracked by their parent pid, no task binding.
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
      << "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n"
      << "MpiDefault=none\nReturnToService=2\nMailProg=/bin/true\n"
      << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
      << "NodeName=dac NodeAddr=127.0.0.1 CPUs="
      << std::max(1u, std::thread::hardware_concurrency()) << " State=UNKNOWN\n"
      << "PartitionName=dac Nodes=dac Default=YES MaxTime=INFINITE State=UP\n";
    WriteText(conf_, c.str());
    pids_.push_back(
        {"slurmctld", Spawn({FindProgram("slurmctld"), "-D", "-i", "-f", conf_.string()},
                            logs_ / "slurmctld.out")});
    pids_.push_back(
        {"slurmd", Spawn({FindProgram("slurmd"), "-D", "-N", "dac", "-f", conf_.string()},
                         logs_ / "slurmd.out")});
    WaitFor("slurmctld and slurmd (node dac idle in sinfo)",
            [&] { return RunProcess(Env() + "sinfo -h -n dac -o %T").output == "idle\n"; });
  }

  // The environment a Slurm client command of this cluster runs in, as an `env` prefix.
  std::string Env() const { return "env SLURM_CONF=" + conf_.string() + " "; }

  // `scontrol show job` of job `id` once it has ended (a state other than pending, running,
  // configuring or completing), or its last line after `limit`.
  std::string WaitForJob(const std::string& id, std::chrono::seconds limit) {
    const auto until = Clock::now() + limit;
    std::string state;
    while (Clock::now() < until) {
      state = RunProcess(Env() + "scontrol show job -o " + id).output;
      bool running = state.empty();
      for (const char* s : {"=PENDING", "=RUNNING", "=CONFIGURING", "=COMPLETING"}) {
        running = running || state.find(std::string("JobState") + s) != std::string::npos;
      }
      if (!running) return state;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return "still running after " + std::to_string(limit.count()) + " s: " + state;
  }

  std::string Stop() {
    std::string report;
    if (!conf_.empty() && Alive("slurmctld")) {
      RunProcess(Env() + "scancel --full --quiet --user " + std::to_string(::getuid()));
      const auto until = Clock::now() + std::chrono::seconds(10);
      while (Clock::now() < until && !RunProcess(Env() + "squeue -h -o %i").output.empty()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    // slurmd first (its job steps go with it), the controller, then munged which both use.
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) {
      if (it->pid <= 0) continue;
      ::kill(it->pid, SIGTERM);
      if (!WaitExit(it->pid, std::chrono::seconds(10))) {
        report += it->name + " ignored SIGTERM for 10 s (killed); ";
        ::kill(it->pid, SIGKILL);
        ::waitpid(it->pid, nullptr, 0);
      }
      it->pid = 0;
    }
    ReapExited();
    for (const std::string& child : LiveChildren()) {
      report += "left running: " + child + "; ";
      ::kill(std::stoi(child), SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ReapExited();
    if (!runtime_.empty()) {
      std::error_code ignored;
      fs::remove_all(runtime_, ignored);
      runtime_.clear();
    }
    return report;
  }

  std::string Logs() const {
    std::string text;
    for (const char* name : {"munged.out", "slurmctld.out", "slurmd.out"}) {
      if (fs::exists(logs_ / name))
        text += std::string("--- ") + name + "\n" + ReadFile(logs_ / name);
    }
    return text;
  }

 private:
  struct Daemon {
    std::string name;
    pid_t pid;
  };

  bool Alive(const std::string& name) {
    for (Daemon& d : pids_) {
      if (d.name != name || d.pid <= 0) continue;
      if (::waitpid(d.pid, nullptr, WNOHANG) == 0) return true;
      d.pid = 0;  // exited (and reaped)
    }
    return false;
  }

  static bool WaitExit(pid_t pid, std::chrono::seconds limit) {
    const auto until = Clock::now() + limit;
    while (Clock::now() < until) {
      const pid_t r = ::waitpid(pid, nullptr, WNOHANG);
      if (r == pid || r < 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // Polls `ready` for 30 s at most; throws naming `what` if a daemon exited or it never got ready.
  template <class F>
  void WaitFor(const std::string& what, F&& ready) {
    const auto until = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < until) {
      if (ready()) return;
      for (Daemon& d : pids_) {
        if (d.pid > 0 && ::waitpid(d.pid, nullptr, WNOHANG) == d.pid) {
          d.pid = 0;
          throw std::runtime_error(d.name + " exited while waiting for " + what + "\n" + Logs());
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    throw std::runtime_error("not ready after 30 s: " + what + "\n" + Logs());
  }

  fs::path logs_;
  fs::path runtime_;
  fs::path socket_;
  fs::path conf_;
  std::vector<Daemon> pids_;
};

TEST(CampaignSlurm, SrunAndSbatchGiveTheLocalTableRowForRow) {
  if (MpiExec().empty()) GTEST_SKIP() << "built without MPI";
  for (const char* program : {"munged", "slurmctld", "slurmd", "srun", "sbatch", "sinfo"}) {
    if (FindProgram(program).empty()) {
      GTEST_SKIP() << program
                   << " not found: install Debian's slurmctld slurmd slurm-client munge "
                      "(cmake/install-deps.sh)";
    }
  }
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const auto dir = OutputDir("campaign_slurm");
  WriteText(dir / "tiny.yaml", kSpec);
  const std::string spec = (dir / "tiny.yaml").string();
  const std::string campaign = ExamplePath("dac_campaign");

  const auto local = RunProcess(campaign + " " + spec + " --no-plots --workers 2 --out " +
                                (dir / "local").string());
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const auto expected = TableWithoutTiming(dir / "local" / "tiny.csv");
  ASSERT_EQ(expected.size(), 9u);  // header + 8 runs

  SlurmCluster cluster(dir);
  ASSERT_NO_THROW(cluster.Start());
  // No leak check under AddressSanitizer, as under mpirun: OpenMPI keeps its allocations.
  const std::string env = cluster.Env() + "ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" ";
  {
    SCOPED_TRACE("srun -n 2 --mpi=pmix");
    const auto r = RunProcess(env + "timeout 60 srun -n 2 --mpi=pmix " + campaign + " " + spec +
                              " --no-plots --out " + (dir / "srun").string());
    ASSERT_EQ(r.exit_code, 0) << r.output << cluster.Logs();
    // One campaign over the two tasks: rank 0 alone reports, with both ranks' workers.
    EXPECT_EQ(Count(r.output, "tiny: 8 runs now, 0 from the journal, 8/8 finished"), 1) << r.output;
    EXPECT_NE(r.output.find("2 workers"), std::string::npos) << r.output;
    const auto got = TableWithoutTiming(dir / "srun" / "tiny.csv");
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "row " << i;
  }
  {
    SCOPED_TRACE("sbatch campaign.sbatch");
    const fs::path job_out = dir / "sbatch.out";
    const auto submit =
        RunProcess(env + "DAC_CAMPAIGN=" + campaign + " sbatch --parsable " +
                   "--ntasks=2 --output=" + job_out.string() + " " + DAC_CAMPAIGN_SBATCH + " " +
                   spec + " " + (dir / "sbatch").string() + " --no-plots");
    ASSERT_EQ(submit.exit_code, 0) << submit.output << cluster.Logs();
    const std::string id = submit.output.substr(0, submit.output.find_first_of(";\n"));
    // The job's end, polled (sbatch --wait polls at 2, 4, 8 ... s).
    const std::string state = cluster.WaitForJob(id, std::chrono::seconds(60));
    const std::string job = fs::exists(job_out) ? ReadFile(job_out) : "(no job output)";
    ASSERT_NE(state.find("JobState=COMPLETED"), std::string::npos) << state << "\n"
                                                                   << job << cluster.Logs();
    EXPECT_NE(state.find("ExitCode=0:0"), std::string::npos) << state;
    EXPECT_EQ(Count(job, "tiny: 8 runs now, 0 from the journal, 8/8 finished"), 1) << job;
    EXPECT_NE(job.find("2 workers"), std::string::npos) << job;
    const auto got = TableWithoutTiming(dir / "sbatch" / "tiny.csv");
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(got[i], expected[i]) << "row " << i;
  }
  EXPECT_EQ(cluster.Stop(), "");
}

}  // namespace
}  // namespace dac::experiments
