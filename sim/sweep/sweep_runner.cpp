#include "sim/sweep/sweep_runner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/error.hpp"
#include "core/h5_file.hpp"
#include "core/interrupt.hpp"
#include "core/io_error.hpp"
#include "core/json_writer.hpp"
#include "core/output_lock.hpp"
#include "core/output_manifest.hpp"
#include "core/output_set.hpp"
#include "core/progress.hpp"
#include "sim/io/snapshot.hpp"

namespace gd::sim::sweep {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kTool = "sim sweep";
constexpr const char* kFailedMarker = "failed";

fs::path parts_of(const fs::path& output) {
  fs::path p = output;
  p += ".parts";
  return p;
}

// The newest checkpoint of a run's parts folder (`checkpoint-NNNNNN.h5`, sim/io/run_store.hpp).
std::optional<fs::path> newest_checkpoint(const fs::path& parts) {
  std::error_code ec;
  std::optional<fs::path> best;
  long best_k = -1;
  for (const auto& e : fs::directory_iterator(parts, ec)) {
    const std::string name = e.path().filename().string();
    long k = 0;
    int end = 0;
    if (std::sscanf(name.c_str(), "checkpoint-%ld.h5%n", &k, &end) == 1 &&
        static_cast<std::size_t>(end) == name.size() && k > best_k) {
      best_k = k;
      best = e.path();
    }
  }
  return best;
}

// The pid holding the flock on `lock` (a job's run lock), or 0. Read from /proc/locks, so
// that asking never takes the lock itself: a probe by flock() would make a `sim run` starting
// at that instant fail with "a run is in progress".
long lock_holder(const fs::path& lock) {
  struct stat st {};
  if (::stat(lock.c_str(), &st) != 0) return 0;
  long file_pid = 0;
  {
    std::ifstream f(lock);
    f >> file_pid;
  }
  std::ifstream locks("/proc/locks");
  if (!locks) {
    // No /proc: a brief shared probe (the race above is then possible, and harmless for status).
    const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return 0;
    const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    ::close(fd);
    return held ? std::max(file_pid, 1L) : 0;
  }
  for (std::string line; std::getline(locks, line);) {
    std::istringstream in(line);
    std::vector<std::string> tok;
    for (std::string t; in >> t;) tok.push_back(t);
    const auto f = std::find(tok.begin(), tok.end(), "FLOCK");
    if (f == tok.end() || f - tok.begin() > 1 || tok.end() - f < 5) continue;  // "->": a waiter
    const long pid = std::atol(f[3].c_str());
    unsigned maj = 0, min = 0;
    unsigned long long ino = 0;
    if (std::sscanf(f[4].c_str(), "%x:%x:%llu", &maj, &min, &ino) != 3) continue;
    if (ino != static_cast<unsigned long long>(st.st_ino)) continue;
    // Overlay file systems report another device in /proc/locks than stat() does: then the pid
    // the holder wrote into the file confirms it.
    if ((maj == major(st.st_dev) && min == minor(st.st_dev)) || pid == file_pid) return pid;
  }
  return 0;
}

double checkpoint_time(const fs::path& ck, double dt) {
  try {
    const H5Reader r(ck);
    return r.number_attribute("/", "step") * dt;
  } catch (const std::exception&) {
    return -1;
  }
}

bool complete_run_file(const fs::path& p) {
  try {
    const H5Reader r(p);
    return r.has(kSnapshotTimes);
  } catch (const std::exception&) {
    return false;
  }
}

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The last error line of `log` after byte `from` (a killed run leaves none).
std::string last_error_line(const fs::path& log, std::uintmax_t from) {
  std::ifstream f(log, std::ios::binary);
  if (!f) return {};
  f.seekg(static_cast<std::streamoff>(from));
  std::string line, error;
  while (std::getline(f, line))
    if (line.find("error:") != std::string::npos) error = line;
  return error;
}

// The simulated time of the newest thermo line (`sim: t 0.1234 s ...`) after byte `from`.
double logged_time(const fs::path& log, std::uintmax_t from) {
  std::error_code ec;
  const auto size = fs::file_size(log, ec);
  if (ec || size <= from) return -1;
  const std::uintmax_t start = std::max<std::uintmax_t>(from, size > 4096 ? size - 4096 : 0);
  std::ifstream f(log, std::ios::binary);
  f.seekg(static_cast<std::streamoff>(start));
  std::string tail((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto at = tail.rfind("sim: t ");
  if (at == std::string::npos) return -1;
  return std::strtod(tail.c_str() + at + 7, nullptr);
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string fmt_time(double t) {
  std::ostringstream s;
  s << std::setprecision(4) << t;
  return s.str();
}

int cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

void write_marker(const fs::path& p, const std::string& text) {
  AtomicPath out(p);
  write_file_checked(out.partial(), text, p.string());
  out.commit();
}

// One `sim run` of a job, started by fork/exec of this binary in the job's folder.
struct Child {
  pid_t pid = -1;
  std::size_t job = 0;
  std::uintmax_t log_from = 0;  // where this attempt's lines start in log.txt
  double t_start = 0;           // simulated time it starts from [s]
  double t_now = 0;
  fs::path packing;  // the packing cache file it may be preparing
  Clock::time_point started;
};

Child launch(const fs::path& dir, const ManifestJob& job, bool resume, int threads,
             const std::vector<std::string>& launcher) {
  const fs::path jd = fs::absolute(dir / job.output.parent_path());
  const fs::path log = dir / job.log;
  std::error_code ec;
  if (fs::exists(jd / kFailedMarker)) fs::remove(jd / kFailedMarker, ec);
  const std::string out = job.output.filename().string();
  // Under a launcher the sim binary is named by its path, after the launcher's words.
  std::vector<std::string> args = launcher;
  args.push_back(launcher.empty() ? std::string("sim")
                                  : fs::read_symlink("/proc/self/exe").string());
  args.insert(args.end(), {"--threads", std::to_string(threads), "run"});
  if (resume) {
    args.insert(args.end(), {"--resume", out});
  } else {
    args.insert(args.end(), {job.scenario.filename().string(), "-o", out});
  }
  std::string cmd;
  for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + a;

  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(log.string(), describe_errno(errno));
  Child c;
  c.log_from = fs::file_size(log, ec);
  const std::string header = "== sim sweep " + utc_now() + ": " + cmd + "\n";
  if (::write(fd, header.data(), header.size()) != static_cast<ssize_t>(header.size())) {
    const int err = errno;
    ::close(fd);
    throw Error(log.string(), describe_errno(err));
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string cwd = jd.string();
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fd);
    throw Error(job.name, "cannot start `sim run`: " + describe_errno(err));
  }
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec. Its own process group: a Ctrl-C at
    // the terminal reaches the sweep, which passes it on and waits for the checkpoints; and a
    // sweep that dies, even by SIGKILL, has its children checkpoint (SIGTERM) and stop.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    if (::chdir(cwd.c_str()) != 0) ::_exit(127);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    if (launcher.empty())
      ::execv("/proc/self/exe", argv.data());
    else
      ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fd);
  c.pid = pid;
  c.job = job.index;
  c.started = Clock::now();
  return c;
}

// What an attempt's exit status means; empty when the job completed.
std::string exit_reason(int status) {
  if (WIFEXITED(status)) {
    if (WEXITSTATUS(status) == 0) return {};
    return "exit " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped";
}

bool stopped_by(int status, int sig) {
  return (WIFEXITED(status) && WEXITSTATUS(status) == 128 + sig) ||
         (WIFSIGNALED(status) && WTERMSIG(status) == sig);
}

std::string state_name(const JobStatus& s) {
  switch (s.state) {
    case State::Done:
      return "done";
    case State::Interrupted:
      return "interrupted at t = " + fmt_time(s.time) + " s";
    case State::Running:
      return "running (locked by pid " + std::to_string(s.pid) + ")" +
             (s.time > 0 ? ", checkpoint at t = " + fmt_time(s.time) + " s" : "");
    case State::Pending:
      return "pending";
    case State::Failed:
      return "failed: " + s.detail +
             (s.resumable ? " (resumable from t = " + fmt_time(s.time) + " s)" : "");
  }
  return "?";
}

nlohmann::json manifest_json(const Spec& spec) {
  nlohmann::json j;
  j["tool"] = kTool;
  j["sweep_file"] = fs::absolute(spec.file).lexically_normal().string();
  j["sweep_hash"] = spec.hash;
  j["hash_function"] = "fnv1a-64 of the sweep file's bytes";
  j["name"] = spec.name;
  j["repetitions"] = spec.repetitions;
  j["seed"] = spec.seed;
  j["seeds"] = spec.seed_per_job ? "per_job" : "per_repetition";
  j["jobs"] = nlohmann::json::array();
  for (std::size_t i = 0; i < spec.jobs.size(); ++i) {
    const Job& job = spec.jobs[i];
    const fs::path d = fs::path("jobs") / job.name;
    j["jobs"].push_back({{"index", i},
                         {"name", job.name},
                         {"base", job.base},
                         {"base_file", fs::absolute(job.base_file).lexically_normal().string()},
                         {"overrides", job.overrides},
                         {"repetition", job.repetition},
                         {"seed", job.seed},
                         {"scenario", (d / "scenario.toml").string()},
                         {"output", (d / "run.h5").string()},
                         {"log", (d / "log.txt").string()},
                         {"dt_s", job.dt},
                         {"duration_s", job.duration}});
  }
  return j;
}

bool same_scenario(const std::string& a, const std::string& b) {
  try {
    return toml::parse(a) == toml::parse(b);
  } catch (const toml::parse_error&) {
    return false;
  }
}

std::string marker_owner(const fs::path& dir) {
  std::ifstream f(dir / kOutputMarker);
  std::string tool;
  if (f) std::getline(f, tool);
  return tool;
}

}  // namespace

Manifest read_manifest(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  if (!fs::is_regular_file(file))
    throw Error(dir.string(), "not a sweep folder of `sim sweep` (no manifest.json)");
  const nlohmann::json j = read_json(file);
  try {
    if (j.at("tool").get<std::string>() != kTool)
      throw Error(file.string(), "not written by sim sweep");
    Manifest m;
    m.hash = j.at("sweep_hash").get<std::string>();
    m.name = j.at("name").get<std::string>();
    m.sweep_file = j.at("sweep_file").get<std::string>();
    for (const auto& e : j.at("jobs")) {
      ManifestJob job;
      job.index = m.jobs.size();
      job.name = e.at("name").get<std::string>();
      job.overrides = e.at("overrides").get<std::vector<std::string>>();
      job.seed = e.at("seed").get<std::uint64_t>();
      job.scenario = e.at("scenario").get<std::string>();
      job.output = e.at("output").get<std::string>();
      job.log = e.at("log").get<std::string>();
      job.dt = e.at("dt_s").get<double>();
      job.duration = e.at("duration_s").get<double>();
      for (const fs::path& p : {job.scenario, job.output, job.log})
        if (p.is_absolute() || p.lexically_normal().string().rfind("..", 0) == 0)
          throw Error(file.string(), "job " + job.name + ": a path outside the folder");
      m.jobs.push_back(std::move(job));
    }
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string(), std::string("not a sim sweep manifest: ") + e.what());
  }
}

Manifest prepare_sweep_dir(const Spec& spec, const fs::path& dir_in, const Provenance& prov) {
  const fs::path dir = without_trailing_separator(dir_in);
  std::error_code ec;
  if (fs::is_directory(dir, ec) && fs::exists(dir / "manifest.json", ec) &&
      marker_owner(dir) == kTool) {
    // An earlier sweep's folder: continue it only when it is the same sweep.
    Manifest m = read_manifest(dir);
    if (m.hash != spec.hash)
      throw Error(dir.string(), "holds the sweep of another sweep file (" + m.sweep_file +
                                    ", hash " + m.hash + "; " + spec.file.string() + " is " +
                                    spec.hash + "); refusing to mix them: choose a new folder");
    if (m.jobs.size() != spec.jobs.size())
      throw Error(dir.string(), "its manifest has " + std::to_string(m.jobs.size()) +
                                    " jobs, the sweep file gives " +
                                    std::to_string(spec.jobs.size()));
    for (std::size_t i = 0; i < m.jobs.size(); ++i) {
      const fs::path sc = dir / m.jobs[i].scenario;
      if (m.jobs[i].name != spec.jobs[i].name || !fs::is_regular_file(sc))
        throw Error(sc.string(), "missing: the folder is not the sweep's any more");
      if (!same_scenario(read_all(sc), spec.jobs[i].scenario))
        throw Error(sc.string(),
                    "differs from the scenario the sweep file gives now (did its base "
                    "change?); refusing to mix results: choose a new folder");
    }
    fs::create_directories(dir / "slurm", ec);
    return m;
  }
  OutputSet set(kTool);
  AtomicPath out(dir, AtomicPath::Kind::Directory, false, &set);
  nlohmann::json j = manifest_json(spec);
  j["provenance"] = prov.to_json();
  for (const Job& job : spec.jobs) {
    const fs::path d = out.partial() / "jobs" / job.name;
    fs::create_directories(d);
    write_file_checked(d / "scenario.toml", job.scenario,
                       (dir / "jobs" / job.name / "scenario.toml").string());
  }
  fs::create_directories(out.partial() / "slurm");
  write_file_checked(out.partial() / "manifest.json", j.dump(2) + "\n",
                     (dir / "manifest.json").string());
  out.commit();
  set.commit();
  return read_manifest(dir);
}

JobStatus job_status(const fs::path& dir, const ManifestJob& job) {
  JobStatus s;
  const fs::path out = dir / job.output, parts = parts_of(out);
  const auto ck = newest_checkpoint(parts);
  if (ck) {
    s.time = checkpoint_time(*ck, job.dt);
    s.resumable = s.time >= 0;
  }
  if (const long pid = lock_holder(parts / "lock"); pid > 0) {
    s.state = State::Running;
    s.pid = pid;
    return s;
  }
  std::error_code ec;
  if (!ck && fs::exists(out, ec)) {
    if (complete_run_file(out)) {
      s.state = State::Done;
      return s;
    }
    s.state = State::Failed;
    s.detail = out.filename().string() + " cannot be read as a run file";
    return s;
  }
  const fs::path marker = out.parent_path() / kFailedMarker;
  if (fs::exists(marker, ec)) {
    s.state = State::Failed;
    s.detail = read_all(marker);
    while (!s.detail.empty() && (s.detail.back() == '\n' || s.detail.back() == '\r'))
      s.detail.pop_back();
    return s;
  }
  s.state = ck ? State::Interrupted : State::Pending;
  return s;
}

std::size_t print_status(std::ostream& out, const fs::path& dir, const Manifest& m) {
  std::size_t width = 4;
  for (const auto& j : m.jobs) width = std::max(width, j.name.size());
  std::map<State, std::size_t> n;
  out << std::left << std::setw(5) << "#" << std::setw(static_cast<int>(width + 2)) << "job"
      << std::setw(8) << "seed"
      << "state\n";
  for (const auto& j : m.jobs) {
    const JobStatus s = job_status(dir, j);
    ++n[s.state];
    out << std::left << std::setw(5) << j.index << std::setw(static_cast<int>(width + 2)) << j.name
        << std::setw(8) << j.seed << state_name(s) << "\n";
  }
  out << m.jobs.size() << " jobs: " << n[State::Done] << " done, " << n[State::Running]
      << " running, " << n[State::Interrupted] << " interrupted, " << n[State::Pending]
      << " pending, " << n[State::Failed] << " failed\n";
  return m.jobs.size() - n[State::Done];
}

namespace {

// The local scheduler: `jobs` children at a time, reaped by polling.
class Scheduler {
 public:
  Scheduler(const fs::path& dir, const Manifest& m, const RunOptions& opt, int threads)
      : dir_(dir), m_(m), opt_(opt), threads_(threads), terminal_(::isatty(2) != 0) {}

  int run(std::vector<std::size_t> todo) {
    install_interrupt_handlers();
    start_ = Clock::now();
    for (const std::size_t k : todo) total_ += m_.jobs[k].duration;
    std::vector<std::size_t> queue = todo;
    while (true) {
      if (const int sig = interrupt_signal(); sig != 0 && !stopping_) stop(sig);
      reap();
      if (!stopping_) start_jobs(queue);
      if (children_.empty() && (queue.empty() || stopping_)) break;
      if (children_.empty() && !waiting_msg_) {
        // Only jobs locked by other processes are left (a killed sweep's children still
        // checkpointing, or a Slurm task): wait for them to let go.
        std::cerr << "sim sweep: waiting for " << queue.size()
                  << " job(s) that another process is running\n";
        waiting_msg_ = true;
      }
      report(false);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    report(true);
    if (stopping_) {
      std::cerr << "sim sweep: stopped by signal " << stop_signal_
                << "; the running jobs wrote checkpoints: run the same command to continue\n";
      return 128 + stop_signal_;
    }
    return failed_.empty() ? 0 : 1;
  }

  const std::vector<std::pair<std::size_t, std::string>>& failed() const { return failed_; }

 private:
  void stop(int sig) {
    stopping_ = true;
    stop_signal_ = sig;
    child_signal_ = opt_.launcher.empty() ? sig : SIGUSR1;
    for (const Child& c : children_) ::kill(c.pid, child_signal_);
    if (!opt_.quiet && !children_.empty())
      std::cerr << "\nsim sweep: signal " << sig << ": waiting for " << children_.size()
                << " job(s) to write their checkpoints\n";
  }

  fs::path packing_of(std::size_t k) {
    if (!opt_.packing_cache) return {};
    auto it = packing_.find(k);
    if (it == packing_.end()) {
      fs::path p;
      try {
        p = opt_.packing_cache(read_all(dir_ / m_.jobs[k].scenario));
      } catch (const std::exception&) {
        // The job itself will report it.
      }
      it = packing_.emplace(k, p).first;
    }
    return it->second;
  }

  void start_jobs(std::vector<std::size_t>& queue) {
    for (auto it = queue.begin();
         it != queue.end() && static_cast<int>(children_.size()) < opt_.jobs;) {
      const std::size_t k = *it;
      const ManifestJob& job = m_.jobs[k];
      const JobStatus s = job_status(dir_, job);
      if (s.state == State::Done) {
        it = queue.erase(it);
        total_ -= job.duration;
        continue;
      }
      if (s.state == State::Running) {
        ++it;
        continue;
      }
      const bool resume = s.resumable;
      fs::path packing;
      if (!resume) {
        packing = packing_of(k);
        std::error_code ec;
        const bool shared = !packing.empty() && !fs::exists(packing, ec) &&
                            std::any_of(children_.begin(), children_.end(),
                                        [&](const Child& c) { return c.packing == packing; });
        if (shared) {
          ++it;
          continue;
        }
      }
      Child c = launch(dir_, job, resume, threads_, opt_.launcher);
      c.packing = packing;
      c.t_start = c.t_now = resume ? s.time : 0;
      done_ += c.t_start;
      base_ += c.t_start;
      if (!opt_.quiet) {
        clear_line();
        std::cerr << "sim sweep: " << (resume ? "resuming " : "starting ") << job.name
                  << (resume ? " from t = " + fmt_time(s.time) + " s" : "") << "\n";
      }
      children_.push_back(std::move(c));
      waiting_msg_ = false;
      it = queue.erase(it);
    }
  }

  void reap() {
    for (auto it = children_.begin(); it != children_.end();) {
      int status = 0;
      const pid_t r = ::waitpid(it->pid, &status, WNOHANG);
      if (r == 0) {
        const double t = logged_time(dir_ / m_.jobs[it->job].log, it->log_from);
        if (t > it->t_now) {
          done_ += t - it->t_now;
          it->t_now = t;
        }
        ++it;
        continue;
      }
      if (r < 0 && errno == EINTR) continue;
      finished(*it, r < 0 ? -1 : status);
      it = children_.erase(it);
    }
  }

  void finished(const Child& c, int status) {
    const ManifestJob& job = m_.jobs[c.job];
    const double wall = std::chrono::duration<double>(Clock::now() - c.started).count();
    done_ += job.duration - c.t_now;
    force_report_ = true;
    clear_line();
    if (status != -1 && exit_reason(status).empty()) {
      ++completed_;
      if (!opt_.quiet)
        std::cerr << "sim sweep: " << job.name << " done (" << format_duration(wall) << ")\n";
      return;
    }
    if (stopping_ && status != -1 && stopped_by(status, child_signal_)) return;
    const std::string why = status == -1 ? "lost track of the process" : exit_reason(status);
    const fs::path log = dir_ / job.log;
    const std::string line = last_error_line(log, c.log_from);
    const std::string detail = why + (line.empty() ? "" : ": " + line);
    try {
      write_marker(dir_ / job.output.parent_path() / kFailedMarker, detail + "\n");
    } catch (const Error& e) {
      std::cerr << "sim sweep: warning: " << e.what() << "\n";
    }
    failed_.emplace_back(c.job, detail);
    std::cerr << "sim sweep: " << job.name << " failed (" << detail << "); log: " << log.string()
              << "\n";
  }

  void clear_line() {
    if (terminal_ && drawn_) std::cerr << "\r\033[K";
    drawn_ = false;
  }

  void report(bool final) {
    if (opt_.quiet) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_report_).count();
    // A log gets a line every 30 s and one after each job that ends.
    if (!final && !force_report_ && since < (terminal_ ? 1.0 : 30.0)) return;
    if (final && !terminal_) return;
    force_report_ = false;
    last_report_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double made = done_ - base_;
    const double left = std::max(0.0, total_ - done_);
    std::ostringstream line;
    line << "sim sweep: " << completed_ << " done, " << children_.size() << " running, "
         << failed_.size() << " failed; " << std::fixed << std::setprecision(0)
         << (total_ > 0 ? 100 * std::min(1.0, done_ / total_) : 100) << " % of "
         << std::defaultfloat << std::setprecision(4) << total_ << " s simulated";
    if (made > 0 && elapsed > 0 && left > 0)
      line << ", ETA " << format_duration(left / (made / elapsed));
    if (terminal_) {
      std::cerr << "\r\033[K" << line.str() << (final ? "\n" : "") << std::flush;
      drawn_ = !final;
    } else {
      std::cerr << line.str() << "\n";
    }
  }

  const fs::path& dir_;
  const Manifest& m_;
  const RunOptions& opt_;
  int threads_;
  bool terminal_;
  std::vector<Child> children_;
  std::map<std::size_t, fs::path> packing_;
  std::vector<std::pair<std::size_t, std::string>> failed_;
  std::size_t completed_ = 0;
  double total_ = 0, done_ = 0, base_ = 0;  // simulated seconds: all, reached, at start
  bool stopping_ = false, waiting_msg_ = false, drawn_ = false, force_report_ = false;
  int stop_signal_ = 0;
  int child_signal_ = 0;  // what the children got: the signal, or SIGUSR1 under a launcher
  Clock::time_point start_, last_report_{};
};

// Array tasks of one sweep run in separate processes, often at once: two that would prepare the
// same packing take turns (a flock on DIR/slurm/<packing>.lock), so the second reads the first's
// packing from the cache instead of failing on its locked cache file after a whole preparation.
class PackingTurn {
 public:
  PackingTurn(const fs::path& dir, const fs::path& packing, const std::string& job, bool quiet) {
    std::error_code ec;
    if (packing.empty() || fs::exists(packing, ec)) return;
    fs::create_directories(dir / "slurm", ec);
    const fs::path lock = dir / "slurm" / (packing.filename().string() + ".lock");
    bool told = false;
    while (!fs::exists(packing, ec)) {
      throw_if_interrupted();
      const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd < 0) return;  // no turn-taking possible: the job then runs as it would alone
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        fd_ = fd;
        return;
      }
      ::close(fd);
      if (!told && !quiet)
        std::cerr << "sim sweep: " << job << ": waiting for another job preparing its packing ("
                  << packing.string() << ")\n";
      told = true;
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  }
  ~PackingTurn() {
    if (fd_ >= 0) ::close(fd_);
  }
  PackingTurn(const PackingTurn&) = delete;
  PackingTurn& operator=(const PackingTurn&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

std::vector<std::string> launcher_words(const std::string& text) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string w; in >> w;) words.push_back(w);
  if (words.empty()) {
    if (!text.empty()) throw Error("--launcher", "empty");
    return words;
  }
  const std::string& prog = words.front();
  const auto runnable = [](const fs::path& p) { return ::access(p.c_str(), X_OK) == 0; };
  bool found = false;
  if (prog.find('/') != std::string::npos) {
    found = runnable(prog);
  } else {
    const char* path = std::getenv("PATH");
    std::istringstream dirs(path ? path : "");
    for (std::string d; !found && std::getline(dirs, d, ':');)
      found = runnable(fs::path(d.empty() ? "." : d) / prog);
  }
  if (!found) throw Error("--launcher", prog + ": no such program (not in PATH)");
  return words;
}

int run_local(const fs::path& dir_in, const Manifest& m, const RunOptions& opt) {
  const fs::path dir = without_trailing_separator(dir_in);
  // One local sweep per folder at a time (a job's own lock keeps out everything else).
  const OutputLock lock(dir);
  std::vector<std::size_t> todo;
  std::size_t done = 0;
  for (const auto& j : m.jobs) {
    if (job_status(dir, j).state == State::Done)
      ++done;
    else
      todo.push_back(j.index);
  }
  const int jobs = std::max(1, opt.jobs);
  const int threads = opt.threads > 0 ? opt.threads : std::max(1, cores() / jobs);
  if (!opt.quiet)
    std::cerr << "sim sweep: " << m.jobs.size() << " jobs, " << done << " done already, "
              << todo.size() << " to run, " << jobs << " at a time with " << threads
              << " thread(s) each\n";
  RunOptions o = opt;
  o.jobs = jobs;
  Scheduler sched(dir, m, o, threads);
  const int rc = sched.run(todo);
  if (rc == 1) {
    std::string names;
    for (const auto& [k, why] : sched.failed())
      names += (names.empty() ? "" : ", ") + m.jobs[k].name;
    throw Error(dir.string(), std::to_string(sched.failed().size()) + " of " +
                                  std::to_string(m.jobs.size()) + " jobs failed: " + names +
                                  " (logs: " + (dir / "jobs" / "<job>" / "log.txt").string() +
                                  "); run the same command to retry them");
  }
  if (rc == 0 && !opt.quiet) std::cerr << "sim sweep: all " << m.jobs.size() << " jobs done\n";
  return rc;
}

int run_job(const fs::path& dir_in, const Manifest& m, std::size_t index, const RunOptions& opt) {
  const fs::path dir = without_trailing_separator(dir_in);
  if (index >= m.jobs.size())
    throw Error(dir.string(), "no job " + std::to_string(index) + " (the sweep has " +
                                  std::to_string(m.jobs.size()) + ", numbered from 0)");
  const ManifestJob& job = m.jobs[index];
  const JobStatus s = job_status(dir, job);
  if (s.state == State::Done) {
    if (!opt.quiet) std::cerr << "sim sweep: " << job.name << " is done already\n";
    return 0;
  }
  if (s.state == State::Running)
    throw Error((dir / job.output).string(),
                "another process runs this job (pid " + std::to_string(s.pid) + ")");
  RunOptions o = opt;
  o.jobs = 1;
  const int threads = opt.threads > 0 ? opt.threads : cores();
  install_interrupt_handlers();
  fs::path packing;
  if (!s.resumable && opt.packing_cache) {
    try {
      packing = opt.packing_cache(read_all(dir / job.scenario));
    } catch (const std::exception&) {
      // The job itself will report it.
    }
  }
  const PackingTurn turn(dir, packing, job.name, opt.quiet);
  Scheduler sched(dir, m, o, threads);
  const int rc = sched.run({index});
  if (rc == 1) throw Error(job.name, sched.failed().front().second);
  return rc;
}

}  // namespace gd::sim::sweep
