#include "pipeline/runner.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <map>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/file_status.hpp"
#include "pipeline/mpi/ranks.hpp"
#include "pipeline/output_folder.hpp"
#include "pipeline/progress.hpp"

namespace cellmap {

namespace fs = std::filesystem;

std::string version() { return CELLMAP_VERSION; }

std::filesystem::path StageContext::output(const std::string& name) {
  outputs_.push_back(name);
  const fs::path file = staging_ / name;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec)
    throw OutputError("cannot create the folder " + file.parent_path().string() + ": " +
                      ec.message());
  return file;
}

void StageContext::warn(const std::string& message) {
  spdlog::warn("{}", message);
  warnings_.push_back(message);
}

void StageContext::judge(bool pass, const std::string& summary) {
  if (!pass) warn(summary);
  judgements_.push_back({pass, summary});
}

void PipelineConfig::visit(FieldVisitor& v) {
  v.path("dataset", dataset, "the dataset folder the stages read (format: datasets/README.md)");
  v.path("output", output, "the folder outputs and report.json go to; default out/<config name>");
  v.text("name", name, "a name for this pipeline, for the report");
}

void PipelineConfig::check(ConfigCheck& c) const {
  c.require(dataset.empty() || isDirectory(dataset), "dataset",
            "no such folder: " + dataset.string());
  c.require(output.empty() || !pathExists(output) || isDirectory(output), "output",
            "is a file, not a folder: " + output.string());
}

namespace {

struct Override {
  std::string key;
  std::string value;
  std::string text;
};

Override parseOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("expected KEY=VALUE, e.g. map.octomap.resolution=5mm",
                      Location{"--set " + text, std::nullopt, {}});
  return Override{text.substr(0, eq), text.substr(eq + 1), text};
}

/// A --set value as YAML (a number, a list, a map), else as the text it is. Checked as a YAML
/// file is (yaml_io.hpp) before and after yaml-cpp reads it.
YAML::Node parseValue(const Override& o) {
  const std::string where = "--set " + o.text;
  checkYamlText(o.value, where);
  try {
    YAML::Node n = YAML::Load(o.value);
    checkYamlTree(n, where);
    if (n.IsDefined() && !n.IsNull()) return n;
  } catch (const YAML::Exception&) {
  }
  return YAML::Node(o.value);
}

std::string stageNameOf(const YAML::Node& entry) {
  if (entry.IsMap() && entry["stage"] && entry["stage"].IsScalar()) return entry["stage"].Scalar();
  return {};
}

/// Applies one --set to the YAML tree and records where the value came from.
void applyOverride(YAML::Node root, const Override& o, ConfigSource& source) {
  const Location at{"--set " + o.text, std::nullopt, o.key};
  if (o.key == "dataset" || o.key == "output" || o.key == "name") {
    root[o.key] = parseValue(o);
    source.addOverride(o.key, o.text);
    return;
  }
  YAML::Node stages = root["stages"];
  if (!stages.IsSequence()) throw ConfigError("the config has no list of stages to override", at);

  std::size_t index = 0;
  std::string key;
  if (o.key.rfind("stages[", 0) == 0) {
    const auto close = o.key.find("].");
    if (close == std::string::npos) throw ConfigError("expected stages[N].KEY=VALUE", at);
    try {
      index = std::stoul(o.key.substr(7, close - 7));
    } catch (const std::exception&) {
      throw ConfigError("expected stages[N].KEY=VALUE with a number N", at);
    }
    if (index >= stages.size())
      throw ConfigError("the pipeline has " + std::to_string(stages.size()) + " stages (0.." +
                            std::to_string(stages.size() - 1) + ")",
                        at);
    key = o.key.substr(close + 2);
  } else {
    // <family>.<variant>.<key>: the longest stage name that prefixes the key.
    std::vector<std::size_t> matches;
    std::string name;
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const std::string n = stageNameOf(stages[i]);
      if (!n.empty() && o.key.size() > n.size() + 1 && o.key.compare(0, n.size(), n) == 0 &&
          o.key[n.size()] == '.') {
        if (n.size() > name.size()) matches.clear(), name = n;
        if (n == name) matches.push_back(i);
      }
    }
    if (matches.empty()) {
      std::string list;
      for (std::size_t i = 0; i < stages.size(); ++i)
        list += (list.empty() ? "" : ", ") + stageNameOf(stages[i]);
      throw ConfigError(
          "no stage of this pipeline matches; expected dataset, output, name, "
          "<stage>.<key> or stages[N].<key> with a stage among: " +
              list,
          at);
    }
    if (matches.size() > 1) {
      std::string list;
      for (const auto m : matches)
        list += (list.empty() ? "" : ", ") + ("stages[" + std::to_string(m) + "]");
      throw ConfigError("stage " + name + " appears more than once (" + list +
                            "); say which, e.g. --set stages[" + std::to_string(matches[0]) + "]." +
                            o.key.substr(name.size() + 1) + "=" + o.value,
                        at);
    }
    index = matches[0];
    key = o.key.substr(name.size() + 1);
  }
  if (key.empty() || key == "stage")
    throw ConfigError("cannot override the stage name itself; edit the config instead", at);
  YAML::Node entry = stages[index];
  if (!entry.IsMap()) throw ConfigError("stages[" + std::to_string(index) + "] is not a map", at);
  entry[key] = parseValue(o);
  source.addOverride("stages[" + std::to_string(index) + "]." + key, o.text);
}

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

}  // namespace

Plan loadPlan(const Registry& registry, const fs::path& config_file,
              const std::vector<std::string>& overrides, const std::optional<fs::path>& output) {
  YamlNode root = YamlNode::loadFile(config_file);
  const std::string file = config_file.string();
  if (!root.isMap())
    throw ConfigError("a pipeline config must be a map with a list 'stages'",
                      Location{file, 1, {}});

  ConfigSource source(file);
  for (const auto& text : overrides) applyOverride(root.raw(), parseOverride(text), source);

  const fs::path base = fs::absolute(config_file).parent_path();
  ConfigReader top_reader(root, source, "", "", base, {"stages"});
  const PipelineConfig top = readConfig<PipelineConfig>(top_reader);

  Plan plan;
  plan.config_file = config_file;
  plan.overrides = overrides;
  plan.dataset = top.dataset;
  plan.name = top.name.empty() ? config_file.stem().string() : top.name;
  plan.output = output ? fs::absolute(*output).lexically_normal() : top.output;
  if (output && pathExists(plan.output) && !isDirectory(plan.output))
    throw ConfigError("is a file, not a folder",
                      Location{"--output " + output->string(), std::nullopt, "output"});
  if (plan.output.empty())
    plan.output = (fs::current_path() / "out" / config_file.stem()).lexically_normal();

  if (!root.has("stages"))
    throw ConfigError("missing key 'stages': the list of stages to run",
                      Location{file, 1, "stages"});
  const YamlNode stages = root["stages"];
  if (!stages.isSequence() || stages.size() == 0)
    throw ConfigError("expected a non-empty list of stages", stages.where());

  std::map<std::string, std::pair<std::string, std::string>> produced;  // name -> (type, label)
  Artifacts known;  // what preflights learn of the artifacts before the work
  PreflightContext preflight(known, plan.dataset);
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const YamlNode entry = stages[i];
    const std::string prefix = "stages[" + std::to_string(i) + "]";
    Location at = entry.where();
    at.key = prefix;
    if (!entry.isMap() || !entry.has("stage"))
      throw ConfigError(
          "expected a map with the key 'stage' naming the stage, e.g. 'stage: map.octomap'", at);
    const std::string name = entry["stage"].isScalar() ? entry["stage"].asString() : "";
    at.key = prefix + ".stage";
    const StageInfo& info = registry.get(name, at);

    PlannedStage planned;
    planned.index = static_cast<int>(i);
    planned.name = name;
    planned.label = prefix + " (" + name + ")";
    ConfigReader reader(entry, source, planned.label, prefix, base, {"stage"});
    planned.stage = info.make(reader, planned.config);

    at.key = planned.label;
    for (const auto& in : planned.stage->inputs()) {
      const auto it = produced.find(in.name);
      if (it == produced.end())
        throw ConfigError(
            "needs the " + in.type + " '" + in.name + "', which no earlier stage produces", at);
      if (it->second.first != in.type)
        throw ConfigError("needs '" + in.name + "' as a " + in.type + ", but " + it->second.second +
                              " produces it as a " + it->second.first,
                          at);
    }
    // The files it reads and what its inputs will be, before any stage runs; an error that names
    // no file of its own is placed at this stage's entry.
    try {
      planned.stage->preflight(preflight);
    } catch (const Error& e) {
      if (!e.where().file.empty()) throw;
      Location here = at;
      if (!e.where().key.empty()) here.key += "." + e.where().key;
      throw Error(e.message(), here, e.exit());
    }
    for (const auto& out : planned.stage->outputs()) produced[out.name] = {out.type, planned.label};
    plan.stages.push_back(std::move(planned));
  }
  return plan;
}

const char* verdictName(Verdict v) {
  switch (v) {
    case Verdict::Pass:
      return "pass";
    case Verdict::Fail:
      return "fail";
    case Verdict::Unchecked:
      break;
  }
  return "unchecked";
}

namespace {

/// A rank other than 0 of an mpirun launch: the stages up to the first that spreads over the
/// ranks, writing into a private folder that is removed at the end; no output folder (rank 0's
/// alone), no report, no lock. A config without such a stage leaves this rank idle.
RunResult runOnRank(Plan& plan) {
  std::size_t last = plan.stages.size();
  for (std::size_t i = 0; i < plan.stages.size() && last == plan.stages.size(); ++i)
    if (plan.stages[i].stage->spreadsOverRanks()) last = i;
  if (last == plan.stages.size()) return {};
  struct Scratch {
    fs::path folder = fs::temp_directory_path() / ("cellmap-rank-" + std::to_string(ranks::rank()) +
                                                   "-" + std::to_string(::getpid()));
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(folder, ec);
    }
  } scratch;
  fs::create_directories(scratch.folder);
  Artifacts artifacts;
  for (std::size_t i = 0; i <= last; ++i) {
    PlannedStage& s = plan.stages[i];
    StageContext context(artifacts, plan.dataset, scratch.folder, {});
    try {
      s.stage->run(context);
    } catch (const std::exception& e) {
      throw Error(e.what(), Location{{}, std::nullopt, s.label}, static_cast<Exit>(exitCode(e)));
    }
  }
  return {};
}

}  // namespace

RunResult runPlan(Plan& plan, const RunOptions& options) {
  if (ranks::rank() != 0) return runOnRank(plan);
  const auto t_start = std::chrono::steady_clock::now();

  nlohmann::json report;
  report["cellmap_version"] = version();
  report["config"] = fs::absolute(plan.config_file).lexically_normal().string();
  report["overrides"] = plan.overrides;
  report["name"] = plan.name;
  report["dataset"] = plan.dataset.string();
  report["output"] = plan.output.string();
  report["started"] = isoNow();
  report["stages"] = nlohmann::json::array();
  const auto seconds = [&t_start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };

  // One writer per output folder, from before the first byte; the whole folder is built beside
  // it and swapped in at the end (pipeline/output_folder.hpp). A failed run's report stays out
  // of a later good run's folder.
  OutputFolder out(plan.output, OutputFolderOptions{OldFiles::Keep, {"report.failed.json"}, true});
  const fs::path& staging = out.staging();
  const std::string output_text = plan.output.string();

  // A failure of the stage `label` (or of the commit): the report goes beside the earlier outputs,
  // which stay as they were, and the error names both in one line.
  const auto failed = [&](const std::exception& e, const std::string& label) {
    report["status"] = "failed";
    report["seconds"] = seconds();
    out.discard();  // first: on a full disk, its space is what the report needs
    const fs::path failed_report = plan.output / "report.failed.json";
    std::string where_report;
    try {
      writeTextAtomically(failed_report, report.dump(2) + "\n");
      where_report = "; this run's report is " + failed_report.string();
    } catch (const std::exception&) {
      where_report = "; no report could be written there";
    }
    return Error(out.inOutputTerms(e.what()) + "; the earlier outputs in " + output_text +
                     " are untouched" + where_report,
                 Location{{}, std::nullopt, label}, static_cast<Exit>(exitCode(e)));
  };

  Artifacts artifacts;
  std::vector<std::string> staged;
  RunResult result;
  nlohmann::json judgements = nlohmann::json::array();
  for (auto& s : plan.stages) {
    nlohmann::json entry;
    entry["index"] = s.index;
    entry["name"] = s.name;
    entry["config"] = s.config;
    nlohmann::json counts_in = nlohmann::json::object();
    for (const auto& in : s.stage->inputs()) counts_in[in.name] = artifacts.count(in.name);
    entry["inputs"] = counts_in;

    // On a terminal the stage's line shows from its start; the line below replaces it at its end.
    ProgressLine line(s.name, options.show_progress);
    line.start();
    StageContext context(artifacts, plan.dataset, staging, line.callback());
    const auto t0 = std::chrono::steady_clock::now();
    try {
      s.stage->run(context);
      line.finish();
    } catch (const std::exception& e) {
      line.finish();
      entry["seconds"] =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      entry["warnings"] = context.warnings();
      entry["stats"] = context.stats();
      entry["status"] = "failed";
      report["stages"].push_back(entry);
      report["failure"] = {
          {"stage", s.name}, {"index", s.index}, {"message", out.inOutputTerms(e.what())}};
      throw failed(e, s.label);
    }
    const double stage_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json counts_out = nlohmann::json::object();
    for (const auto& o : s.stage->outputs()) counts_out[o.name] = artifacts.count(o.name);
    entry["outputs"] = counts_out;
    entry["seconds"] = stage_seconds;
    entry["warnings"] = context.warnings();
    entry["stats"] = context.stats();
    entry["files"] = context.outputs();
    for (const auto& j : context.judgements()) {
      judgements.push_back({{"stage", s.label}, {"pass", j.pass}, {"summary", j.summary}});
      result.judgements.push_back(s.label + ": " + j.summary);
      if (!j.pass)
        result.verdict = Verdict::Fail;
      else if (result.verdict == Verdict::Unchecked)
        result.verdict = Verdict::Pass;
    }
    entry["status"] = "ok";
    for (const auto& f : context.outputs()) staged.push_back(f);
    report["stages"].push_back(entry);

    std::string counts;
    for (const auto& [k, v] : counts_in.items())
      counts += " " + k + " in " + std::to_string(v.get<std::size_t>());
    for (const auto& [k, v] : counts_out.items())
      counts += " " + k + " out " + std::to_string(v.get<std::size_t>());
    spdlog::info("{:<22} {:8.3f} s {}", s.name, stage_seconds, counts);
  }

  // Everything succeeded: the verdict and the report, then the whole folder at once, with its
  // manifest.
  report["verdict"] = verdictName(result.verdict);
  report["judgements"] = judgements;
  try {
    for (const auto& name : staged)
      if (!pathExists(staging / name))
        throw Error("a stage announced the output " + name + " but did not write it");
    report["status"] = "ok";
    report["files"] = staged;
    report["manifest"] = kManifestName;
    report["seconds"] = seconds();
    writeFileBytes(staging / "report.json", report.dump(2) + "\n");
    (void)out.commit();
  } catch (const std::exception& e) {
    report["failure"] = {{"stage", "commit"}, {"message", out.inOutputTerms(e.what())}};
    throw failed(e, "");
  }
  for (const auto& name : staged) result.outputs.push_back(plan.output / name);
  result.report_file = plan.output / "report.json";
  result.report = std::move(report);
  return result;
}

}  // namespace cellmap
