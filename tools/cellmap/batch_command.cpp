#include "tools/cellmap/batch_command.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/core/file_status.hpp"
#include "pipeline/mpi/ranks.hpp"
#include "pipeline/runner.hpp"
#include "stages/all_stages.hpp"
#include "tools/cellmap/cli_units.hpp"

extern char** environ;

namespace cellmap::cli {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// The command line of a batch.
struct Request {
  std::string config, output;
  std::vector<std::string> datasets, sets;
  int jobs = 1;
};

/// One dataset of the batch and how its run went.
struct Job {
  fs::path dataset;  ///< absolute
  std::string name;  ///< its output folder's name under OUTDIR, unique
  fs::path output;   ///< OUTDIR/name
  int exit_code = -1;
  std::string error;  ///< the first error line of its log, for a run that stopped
  double seconds = 0.0;
  nlohmann::json report;  ///< report.json (or report.failed.json), if written
  pid_t pid = -1;
  Clock::time_point started;
};

/// The output folder names: each dataset folder's name, made unique with _2, _3, ...
void nameJobs(std::vector<Job>& jobs, const fs::path& outdir) {
  std::set<std::string> taken{"batch.json"};
  for (auto& j : jobs) {
    std::string base = j.dataset.filename().string();
    if (base.empty() || base == "." || base == "..") base = "dataset";
    std::string name = base;
    for (int k = 2; !taken.insert(name).second; ++k) name = base + "_" + std::to_string(k);
    j.name = name;
    j.output = outdir / name;
  }
}

fs::path logWhileRunning(const Job& j) { return j.output.parent_path() / ("." + j.name + ".log"); }
fs::path logFile(const Job& j) { return j.output / "cellmap.log"; }

/// Starts `cellmap run` for the job, its stdout and stderr into its log.
void start(Job& j, const Request& a) {
  std::vector<std::string> args{"cellmap", "run", a.config, "--set",
                                "dataset=" + j.dataset.string()};
  for (const auto& s : a.sets) args.insert(args.end(), {"--set", s});
  args.insert(args.end(), {"-o", j.output.string()});
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);

  const std::string log = logWhileRunning(j).string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // The run is one process even when this batch is one rank of several (mpirun -np N cellmap
  // batch): the launcher's variables stay, so this says it.
  std::vector<std::string> env_text{"CELLMAP_NO_RANKS=1"};
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, "CELLMAP_NO_RANKS=", 17) != 0) env_text.emplace_back(*e);
  std::vector<char*> env;
  for (auto& s : env_text) env.push_back(s.data());
  env.push_back(nullptr);
  j.started = Clock::now();
  const int e = posix_spawn(&j.pid, "/proc/self/exe", &actions, nullptr, argv.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (e != 0)
    throw OutputError("cannot start cellmap run for " + j.dataset.string() + ": " +
                      std::strerror(e));
}

/// The first line of the log that starts with "error ", without it.
std::string firstError(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("error ", 0) == 0) return line.substr(6);
  return {};
}

/// After the run: its log into its folder, its report read.
void collect(Job& j, int status) {
  j.seconds = std::chrono::duration<double>(Clock::now() - j.started).count();
  j.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : static_cast<int>(Exit::Internal);
  if (!WIFEXITED(status))
    j.error = "cellmap run ended by signal " + std::to_string(WTERMSIG(status));
  std::error_code ec;
  fs::create_directories(j.output, ec);
  fs::rename(logWhileRunning(j), logFile(j), ec);
  if (j.exit_code != 0 && j.exit_code != static_cast<int>(Exit::VerdictFail) && j.error.empty())
    j.error = firstError(logFile(j));
  for (const char* name : {"report.json", "report.failed.json"}) {
    const fs::path f = j.output / name;
    const bool wanted =
        (std::string(name) == "report.json") == (j.exit_code == 0 || j.exit_code == 5);
    if (!wanted || !isRegularFile(f)) continue;
    try {
      std::ifstream in(f);
      j.report = nlohmann::json::parse(in);
    } catch (const std::exception&) {
    }
  }
}

std::string verdictOf(const Job& j) {
  if (j.report.contains("verdict") && j.report["verdict"].is_string())
    return j.report["verdict"].get<std::string>();
  return "-";
}

std::string statusOf(const Job& j) {
  if (j.exit_code == 0) return "ok";
  if (j.exit_code == static_cast<int>(Exit::VerdictFail)) return "verdict fail";
  return "failed (exit " + std::to_string(j.exit_code) + ")";
}

std::string seconds(double s) {
  std::ostringstream out;
  out.precision(s < 10 ? 2 : 3);
  out << s << " s";
  return out.str();
}

/// The two slowest stages: "map.octomap 3.1 s, localize.icp 1.2 s".
std::string slowest(const Job& j) {
  if (!j.report.contains("stages")) return "-";
  std::vector<std::pair<double, std::string>> times;
  for (const auto& s : j.report["stages"])
    if (s.contains("seconds") && s.contains("name"))
      times.emplace_back(s["seconds"].get<double>(), s["name"].get<std::string>());
  std::sort(times.rbegin(), times.rend());
  std::string out;
  for (std::size_t i = 0; i < std::min<std::size_t>(2, times.size()); ++i)
    out += (out.empty() ? "" : ", ") + times[i].second + " " + seconds(times[i].first);
  return out.empty() ? "-" : out;
}

std::string pad(std::string s, std::size_t n) {
  s.append(s.size() + 2 < n ? n - s.size() : 2, ' ');
  return s;
}

/// The summary table, and below it each failed run's error.
std::string table(const std::vector<Job>& jobs) {
  const std::vector<std::string> head{"dataset", "status", "verdict", "time", "slowest stages"};
  std::vector<std::vector<std::string>> rows{head};
  for (const auto& j : jobs)
    rows.push_back({j.name, statusOf(j), verdictOf(j), seconds(j.seconds), slowest(j)});
  std::vector<std::size_t> width(head.size(), 0);
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size() + 2);
  std::ostringstream out;
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t c = 0; c < r.size(); ++c)
      line += c + 1 < r.size() ? pad(r[c], width[c]) : r[c];
    out << line << "\n";
  }
  for (const auto& j : jobs)
    if (!j.error.empty()) out << j.name << ": " << j.error << "\n";
  return out.str();
}

nlohmann::json toJson(const std::vector<Job>& jobs, const Request& a, int exit_code) {
  nlohmann::json out;
  out["config"] = fs::absolute(a.config).lexically_normal().string();
  out["overrides"] = a.sets;
  out["jobs"] = a.jobs;
  out["exit_code"] = exit_code;
  out["datasets"] = nlohmann::json::array();
  for (const auto& j : jobs) {
    nlohmann::json stages = nlohmann::json::array();
    if (j.report.contains("stages"))
      for (const auto& s : j.report["stages"])
        stages.push_back({{"name", s.value("name", "")}, {"seconds", s.value("seconds", 0.0)}});
    out["datasets"].push_back({{"dataset", j.dataset.string()},
                               {"name", j.name},
                               {"output", j.output.string()},
                               {"log", logFile(j).string()},
                               {"status", statusOf(j)},
                               {"exit_code", j.exit_code},
                               {"error", j.error},
                               {"verdict", verdictOf(j)},
                               {"seconds", j.seconds},
                               {"stages", stages}});
  }
  return out;
}

/// Under mpirun: every rank's runs, sent to rank 0, which fills them into `jobs` (by index).
void gatherOnRankZero(std::vector<Job>& jobs, const std::vector<std::size_t>& mine) {
  if (ranks::rank() != 0) {
    nlohmann::json done = nlohmann::json::array();
    for (const std::size_t i : mine) {
      const Job& j = jobs[i];
      done.push_back({{"index", i},
                      {"exit_code", j.exit_code},
                      {"error", j.error},
                      {"seconds", j.seconds},
                      {"report", j.report}});
    }
    ranks::send(0, done.dump());
    ranks::release();
    return;
  }
  for (int r = 1; r < ranks::size(); ++r) {
    const nlohmann::json done = nlohmann::json::parse(ranks::receive(r));
    for (const auto& d : done) {
      Job& j = jobs.at(d.at("index").get<std::size_t>());
      j.exit_code = d.at("exit_code").get<int>();
      j.error = d.at("error").get<std::string>();
      j.seconds = d.at("seconds").get<double>();
      j.report = d.at("report");
    }
  }
  ranks::release();
}

/// 0, 5 if a verdict failed and nothing stopped, else the highest exit code of a stopped run.
int batchExit(const std::vector<Job>& jobs) {
  int worst_error = 0;
  bool verdict_fail = false;
  for (const auto& j : jobs) {
    if (j.exit_code == static_cast<int>(Exit::VerdictFail))
      verdict_fail = true;
    else if (j.exit_code != 0)
      worst_error = std::max(worst_error, j.exit_code);
  }
  if (worst_error != 0) return worst_error;
  return verdict_fail ? static_cast<int>(Exit::VerdictFail) : 0;
}

}  // namespace

struct BatchCommand::Args : Request {};

BatchCommand::BatchCommand(CLI::App& app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = app.add_subcommand("batch",
                            "run one pipeline config over many datasets, one output folder each, "
                            "and print a summary table");
  sub_->add_option("CONFIG", a.config, "the pipeline config (YAML)")->required();
  sub_->add_option("DATASET", a.datasets, "the dataset folders")->required();
  sub_->add_option("-o,--output", a.output,
                   "the folder for the output folders (one per dataset, named after its folder) "
                   "and batch.json")
      ->required();
  sub_->add_option("--jobs,-j", a.jobs, "datasets run at once (default 1)");
  sub_->add_option("--set", a.sets, "override a config key for every run, as cellmap run's --set");
}

BatchCommand::~BatchCommand() = default;

bool BatchCommand::chosen() const { return sub_->parsed(); }

int BatchCommand::run() const {
  const Args& a = *args_;
  if (a.jobs < 1)
    throw optionError("--jobs", "expected a number >= 1, got " + std::to_string(a.jobs));
  if (!isRegularFile(a.config))
    throw InputError("file does not exist", Location{a.config, std::nullopt, {}});
  const fs::path outdir = fs::absolute(a.output).lexically_normal();
  if (pathExists(outdir) && !isDirectory(outdir))
    throw optionError("--output", "is a file, not a folder: " + a.output);
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (ec) throw OutputError("cannot create the folder " + outdir.string() + ": " + ec.message());
  checkWritable(outdir / "batch.json", "--output");

  std::vector<Job> jobs(a.datasets.size());
  for (std::size_t i = 0; i < jobs.size(); ++i)
    jobs[i].dataset = fs::absolute(a.datasets[i]).lexically_normal();
  for (auto& j : jobs)
    if (j.dataset.filename().empty()) j.dataset = j.dataset.parent_path();  // a trailing slash
  nameJobs(jobs, outdir);

  // Every plan read (and its files checked) here first: a dataset the config cannot run on is a
  // failed row at once, without a child, before any work.
  Registry registry;
  registerAllStages(registry);
  std::vector<Job*> todo;
  std::vector<std::size_t> mine;  // this rank's runs (all of them without mpirun)
  for (auto& j : jobs) {
    std::vector<std::string> sets{"dataset=" + j.dataset.string()};
    sets.insert(sets.end(), a.sets.begin(), a.sets.end());
    try {
      (void)loadPlan(registry, a.config, sets, j.output);
      // Under mpirun the datasets go round the ranks.
      const auto i = static_cast<std::size_t>(&j - jobs.data());
      if (i % static_cast<std::size_t>(ranks::size()) == static_cast<std::size_t>(ranks::rank())) {
        todo.push_back(&j);
        mine.push_back(i);
      }
    } catch (const Error& e) {
      j.exit_code = exitCode(e);
      j.error = e.what();
      if (ranks::rank() != 0) continue;  // rank 0 writes its log
      fs::create_directories(j.output, ec);
      std::ofstream(logFile(j)) << "error " << e.what() << "\n";
    }
  }
  if (ranks::size() > 1)
    spdlog::info("batch: {} datasets over {} ranks, {} at a time on each -> {}", jobs.size(),
                 ranks::size(), a.jobs, outdir.string());
  else
    spdlog::info("batch: {} datasets, {} at a time -> {}", jobs.size(), a.jobs, outdir.string());

  // At most `jobs` children at once; each one's end starts the next.
  std::map<pid_t, Job*> running;
  std::size_t next = 0, done = 0;
  for (const auto& j : jobs)
    if (j.exit_code >= 0) spdlog::info("[{}/{}] {}: {}", ++done, jobs.size(), j.name, statusOf(j));
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && running.size() < static_cast<std::size_t>(a.jobs)) {
      Job& j = *todo[next++];
      start(j, a);
      running[j.pid] = &j;
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw Error(std::string("waiting for cellmap run: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Job& j = *it->second;
    running.erase(it);
    collect(j, status);
    spdlog::info("[{}/{}] {}: {} ({})", ++done, jobs.size(), j.name, statusOf(j),
                 seconds(j.seconds));
  }

  if (ranks::size() > 1) {
    gatherOnRankZero(jobs, mine);
    if (ranks::rank() != 0) return 0;  // rank 0 writes the summary and exits with its code
  }
  const int code = batchExit(jobs);
  writeTextAtomically(outdir / "batch.json", toJson(jobs, a, code).dump(2) + "\n");
  std::cout << table(jobs);
  spdlog::info("wrote {}", (outdir / "batch.json").string());
  return code;
}

}  // namespace cellmap::cli
