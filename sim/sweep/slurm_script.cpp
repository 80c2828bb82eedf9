#include "sim/sweep/slurm_script.hpp"

#include <cctype>
#include <sstream>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/cli.hpp"

namespace gd::sim::sweep {

namespace fs = std::filesystem;

void check_slurm_time(const std::string& t) {
  // [D-]N[:N[:N]]: an optional day count, then one to three colon-separated numbers.
  std::string rest = t;
  if (const auto dash = t.find('-'); dash != std::string::npos) {
    const std::string days = t.substr(0, dash);
    rest = t.substr(dash + 1);
    if (days.empty() || days.find_first_not_of("0123456789") != std::string::npos) rest.clear();
  }
  int groups = 0;
  bool ok = !rest.empty();
  std::size_t start = 0;
  while (ok) {
    const auto colon = rest.find(':', start);
    const std::string g = rest.substr(start, colon == std::string::npos ? colon : colon - start);
    ok = !g.empty() && g.size() <= 6 && g.find_first_not_of("0123456789") == std::string::npos;
    ++groups;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (!ok || groups > 3)
    throw UsageError("--time " + t +
                     ": expected a Slurm time limit (minutes, H:M:S or D-H:M:S, e.g. 12:00:00)");
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string slurm_script(const fs::path& dir_in, const Manifest& m, const SlurmOptions& opt) {
  const fs::path dir = fs::absolute(dir_in).lexically_normal();
  std::string name;
  for (const char c : m.name)
    name +=
        std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ? c : '_';
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# sim sweep " << m.name << ": " << m.jobs.size() << " jobs of " << m.sweep_file
    << " (sweep " << m.hash << ").\n"
    << "# Submit with `sbatch " << (dir / "sweep.slurm").string()
    << "`; follow with `sim sweep --status " << dir.string() << "`.\n"
    << "# Array task K runs job K of manifest.json: skips it when done, resumes it when it was\n"
    << "# interrupted (time limit, node failure), so resubmitting this script continues the "
       "sweep.\n"
    << "#SBATCH --job-name=" << name << "\n"
    << "#SBATCH --array=0-" << (m.jobs.empty() ? 0 : m.jobs.size() - 1);
  if (opt.max_parallel > 0) s << "%" << opt.max_parallel;
  s << "\n#SBATCH --ntasks=" << opt.ntasks << "\n"
    << "#SBATCH --cpus-per-task=" << opt.cpus_per_task << "\n";
  if (!opt.time.empty()) s << "#SBATCH --time=" << opt.time << "\n";
  // SIGTERM to the batch shell (which exec's sim) 2 minutes before the limit: the running job
  // writes its checkpoint well before the SIGKILL.
  s << "#SBATCH --signal=B:TERM@120\n"
    << "#SBATCH --output=" << (dir / "slurm" / "%x_%A_%a.out").string() << "\n"
    << "set -euo pipefail\n"
    << "exec " << shell_quote(opt.sim.string()) << " --threads \"${SLURM_CPUS_PER_TASK:-"
    << opt.cpus_per_task << "}\" sweep --run-job " << shell_quote(dir.string())
    << " \"${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}\"";
  if (!opt.launcher.empty()) s << " --launcher " << shell_quote(opt.launcher);
  s << "\n";
  return s.str();
}

fs::path write_slurm_script(const fs::path& dir, const Manifest& m, const SlurmOptions& opt) {
  const fs::path p = dir / "sweep.slurm";
  AtomicPath out(p);
  write_file_checked(out.partial(), slurm_script(dir, m, opt), p.string());
  out.commit();
  return p;
}

}  // namespace gd::sim::sweep
