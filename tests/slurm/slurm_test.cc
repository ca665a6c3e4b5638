// Scale-out on a real engine (issue 15): the README's Slurm recipe
// (tools/slurm_ingest.sh, one shard per array task, then `survey merge`) run
// by a one-node Slurm that the test starts itself on localhost: munged,
// slurmctld and slurmd as root with their keys, sockets, state and logs in a
// temporary folder and a generated slurm.conf (no systemd, no /etc change).
// The merged store must hold what one machine's ingest writes. Skipped when
// Slurm or munge is not installed (Debian: slurmctld slurmd munge) or when
// not run as root.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "survey/util/error.h"
#include "survey/util/sha256.h"

#include "cli/ingest_cli_support.h"
#include "cli_support.h"
#include "ingest/ingest_support.h"
#include "test_support.h"

namespace survey::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool OnPath(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

// A TCP port nobody listens on now (the kernel's choice for port 0).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  int port = -1;
  if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  if (fd >= 0) close(fd);
  return port;
}

std::string ShortHostName() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  std::string s = name;
  return s.substr(0, s.find('.'));
}

// munged + slurmctld + slurmd on this host, everything in one folder.
// The destructor shuts them down (scontrol shutdown, munged --stop) and
// kills by pid whatever is still up after 10 s.
class LocalSlurm {
 public:
  LocalSlurm() {
    char dir[] = "/tmp/slurmXXXXXX";  // short: the munge socket path must fit in sun_path
    if (mkdtemp(dir) == nullptr) {
      error_ = "mkdtemp failed";
      return;
    }
    dir_ = dir;
    fs::create_directories(dir_ + "/state");
    fs::create_directories(dir_ + "/spool");
    if (!Run("mungekey --create --keyfile=" + dir_ + "/munge.key") ||
        !Run("munged --force --socket=" + dir_ + "/munge.socket --key-file=" + dir_ +
             "/munge.key --pid-file=" + dir_ + "/munged.pid --log-file=" + dir_ +
             "/munged.log --seed-file=" + dir_ + "/munged.seed")) {
      error_ = "munged did not start: " + Slurp(dir_ + "/munged.log");
      return;
    }
    const std::string host = ShortHostName();
    const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
    std::FILE* conf = std::fopen((dir_ + "/slurm.conf").c_str(), "w");
    std::fprintf(conf,
                 "ClusterName=surveytest\n"
                 "SlurmctldHost=%s(127.0.0.1)\n"
                 "SlurmctldPort=%d\nSlurmdPort=%d\n"
                 "AuthType=auth/munge\nCredType=cred/munge\n"
                 "AuthInfo=socket=%s/munge.socket\n"
                 "SlurmUser=root\nSlurmdUser=root\n"
                 "StateSaveLocation=%s/state\nSlurmdSpoolDir=%s/spool\n"
                 "SlurmctldPidFile=%s/slurmctld.pid\nSlurmdPidFile=%s/slurmd.pid\n"
                 "SlurmctldLogFile=%s/slurmctld.log\nSlurmdLogFile=%s/slurmd.log\n"
                 "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
                 "JobAcctGatherType=jobacct_gather/none\n"
                 "AccountingStorageType=accounting_storage/none\nJobCompType=jobcomp/none\n"
                 "SchedulerType=sched/builtin\n"
                 "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n"
                 "MpiDefault=none\nReturnToService=2\n"
                 "NodeName=%s NodeAddr=127.0.0.1 CPUs=%u State=UNKNOWN\n"
                 "PartitionName=test Nodes=%s Default=YES MaxTime=INFINITE State=UP\n",
                 host.c_str(),
                 FreePort(),
                 FreePort(),
                 dir_.c_str(),
                 dir_.c_str(),
                 dir_.c_str(),
                 dir_.c_str(),
                 dir_.c_str(),
                 dir_.c_str(),
                 dir_.c_str(),
                 host.c_str(),
                 cpus,
                 host.c_str());
    std::fclose(conf);
    if (!Run(Env() + "slurmctld -i") || !Run(Env() + "slurmd")) {
      error_ = "slurmctld or slurmd did not start:\n" + Logs();
      return;
    }
    // Up when the node reports idle to the controller.
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline) {
      if (Run(Env() + "sinfo -h -o %t 2>/dev/null | grep -qx idle")) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    error_ = "the node did not become idle in 30 s:\n" + Logs();
  }

  ~LocalSlurm() {
    if (dir_.empty()) return;
    Run(Env() + "scancel --full --quiet --user=root");
    Run(Env() + "scontrol shutdown");
    Run("munged --stop --socket=" + dir_ + "/munge.socket");
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    for (const char* daemon : {"slurmctld", "slurmd", "munged"}) {
      const pid_t pid = std::atoi(Slurp(dir_ + "/" + daemon + ".pid").c_str());
      if (pid <= 0) continue;
      while (kill(pid, 0) == 0 && Clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (kill(pid, 0) == 0) {
        ADD_FAILURE() << daemon << " (pid " << pid << ") still up after shutdown: killed";
        kill(pid, SIGKILL);
      }
    }
    if (!std::getenv("SURVEY_KEEP_TEST_OUTPUT")) fs::remove_all(dir_);
  }

  const std::string& error() const { return error_; }
  // The prefix that points a Slurm command at this cluster.
  std::string Env() const { return "SLURM_CONF=" + dir_ + "/slurm.conf "; }
  std::string Logs() const { return Slurp(dir_ + "/slurmctld.log") + Slurp(dir_ + "/slurmd.log"); }

 private:
  static bool Run(const std::string& cmd) { return std::system(cmd.c_str()) == 0; }
  std::string dir_, error_;
};

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

TEST(SlurmArray, ReadmeRecipeOnALocalSlurmMergesToTheSingleMachineStore) {
  for (const char* program : {"munged", "mungekey", "slurmctld", "slurmd", "sbatch", "scontrol"}) {
    if (!OnPath(program)) {
      GTEST_SKIP() << program << " not found: apt-get install slurmctld slurmd munge to run this "
                   << "test";
    }
  }
  if (geteuid() != 0) GTEST_SKIP() << "slurmd has to run as root to start jobs: run as root";
  const auto start = Clock::now();

  // The README shows the batch script as it is.
  const std::string script = std::string(SURVEY_SOURCE_DIR) + "/tools/slurm_ingest.sh";
  const std::string script_text = Slurp(script);
  ASSERT_FALSE(script_text.empty()) << script;
  EXPECT_NE(Slurp(std::string(SURVEY_SOURCE_DIR) + "/README.md").find(script_text),
            std::string::npos)
      << "README.md does not show " << script << " as it is";

  TempDir tmp;
  const std::string image = SynthScene(tmp, "scene", 600, 500);
  const std::string model = TrainSynthModel(tmp, "scene");
  const std::string options = "--tile-size 256 --model " + model + " " + image;
  CliResult r = RunSurvey(
      "ingest --quiet --db " + tmp.Path("single.gpkg") + " --survey s --date 2011-06-01 " + options,
      tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const auto cluster_start = Clock::now();
  LocalSlurm slurm;
  ASSERT_EQ(slurm.error(), "");
  const double cluster_up_s = Seconds(cluster_start);

  // The README's recipe: the array (3 shards of 1 CPU here), then the merge.
  const std::string jobs = tmp.Path("jobs");
  fs::create_directories(jobs);
  const std::string bin_dir = fs::path(SURVEY_BINARY).parent_path().string();
  const auto submitted = Clock::now();
  const std::string cmd = "cd " + jobs + " && PATH=" + bin_dir + ":$PATH " + slurm.Env() +
                          "sbatch --wait --array=1-3 --cpus-per-task=1 " + script +
                          " s 2011-06-01 " + options + " >" + tmp.Path("sbatch.txt") + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::string job_logs;
  for (const auto& e : fs::directory_iterator(jobs)) {
    if (e.path().extension() == ".out") job_logs += e.path().string() + ":\n" + Slurp(e.path());
  }
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << cmd << "\n"
      << Slurp(tmp.Path("sbatch.txt")) << job_logs << slurm.Logs();
  const double array_s = Seconds(submitted);
  r = RunSurvey("merge --quiet -o " + tmp.Path("merged.gpkg") + " " + jobs + "/shard1.gpkg " +
                    jobs + "/shard2.gpkg " + jobs + "/shard3.gpkg",
                tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string single = StoreContent(tmp.Path("single.gpkg"), "s");
  EXPECT_GT(single.size(), 500u) << single;
  const std::string merged = StoreContent(tmp.Path("merged.gpkg"), "s");
  EXPECT_EQ(Sha256Hex(merged.data(), merged.size()), Sha256Hex(single.data(), single.size()));
  EXPECT_EQ(merged, single);
  std::printf(
      "slurm: cluster up in %.1f s, "
      "sbatch --wait of the 3-task array %.1f s, %.1f s in all\n",
      cluster_up_s,
      array_s,
      Seconds(start));
}

}  // namespace
}  // namespace survey::testing
