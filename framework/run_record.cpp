#include "framework/run_record.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

namespace mf {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path record_path(const Cache& cache, const Pipeline& pipe) {
  Hasher h;
  h.str(pipe.graph_file.string());
  return cache.runs_dir() / (h.finish().hex() + ".json");
}

std::string record_key(const std::string& id, const std::vector<std::string>& variants) {
  return id + "@" + (variants.empty() ? std::string("base") : variants.front());
}

std::string file_stamp(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return std::to_string(st.st_size) + " " +
         std::to_string(static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec);
}

json load_record(const Cache& cache, const Pipeline& pipe) {
  std::ifstream in(record_path(cache, pipe));
  if (!in) return json::object();
  try {
    return json::parse(in);
  } catch (const std::exception&) {
    return json::object();  // a damaged record only costs the explanations of `plan`
  }
}

}  // namespace

std::optional<std::string> save_run_record(const Cache& cache, const Pipeline& pipe, const RunReport& report) {
  json rec = load_record(cache, pipe);
  rec["graph"] = pipe.graph_file.string();
  for (const auto& n : report.nodes) {
    if (n.status != NodeStatus::Ran && n.status != NodeStatus::Cached) continue;
    json node;
    node["type"] = n.type;
    node["version"] = n.version;
    node["key"] = n.key.hex();
    for (const auto& [name, text] : n.params) node["params"][name] = text;
    for (const auto& [port, d] : n.inputs) node["inputs"][port] = d.hex();
    rec["nodes"][record_key(n.id, n.variants)] = node;
  }
  for (const auto& o : report.outputs)
    if (o.status == "written" || o.status == "unchanged")
      if (!o.path.empty()) rec["outputs"][o.path] = o.digest.hex() + " " + file_stamp(o.path);
  std::error_code ec;
  fs::create_directories(cache.runs_dir(), ec);
  try {
    write_atomically(record_path(cache, pipe), ".json", [&](const fs::path& tmp) {
      std::ofstream out(tmp);
      out << rec.dump(1) << "\n";
    });
  } catch (const std::exception& e) {
    return e.what();  // a read-only cache loses only the record
  }
  return std::nullopt;
}

OutputStamps load_output_stamps(const Cache& cache, const Pipeline& pipe) {
  OutputStamps stamps;
  json rec = load_record(cache, pipe);
  if (rec.contains("outputs"))
    for (auto it = rec["outputs"].begin(); it != rec["outputs"].end(); ++it) stamps[it.key()] = it.value().get<std::string>();
  return stamps;
}

bool output_is_current(const OutputStamps& stamps, const fs::path& path, const Digest& digest) {
  auto it = stamps.find(path.string());
  if (it == stamps.end()) return false;
  auto stamp = file_stamp(path);
  return !stamp.empty() && it->second == digest.hex() + " " + stamp;
}

std::vector<PlanLine> plan_pipeline(const Registry& registry, const Pipeline& pipe, const Cache& cache) {
  json rec = load_record(cache, pipe);
  std::vector<Digest> input_digests;
  for (const auto& in : pipe.inputs) input_digests.push_back(input_digest(registry, cache, in, nullptr, null_context()));
  // Per instance: output digests and numbers when known (cached), else empty (it would run).
  std::vector<std::optional<CacheEntry>> known(pipe.nodes.size());
  std::vector<PlanLine> lines;
  for (std::size_t i = 0; i < pipe.nodes.size(); ++i) {
    const auto& inst = pipe.nodes[i];
    PlanLine line{inst.id, inst.type->id, "run", {}};
    std::vector<std::string> waits;
    std::vector<Digest> digests;
    for (const auto& s : inst.inputs) {
      if (s.kind == Source::Kind::None) digests.push_back({});
      else if (s.kind == Source::Kind::GraphInput) digests.push_back(input_digests[s.index]);
      else if (known[s.index]) digests.push_back(known[s.index]->outputs[s.port].digest);
      else {
        digests.push_back({});
        waits.push_back(pipe.nodes[s.index].id);
      }
    }
    std::vector<ParamValue> params;
    std::vector<std::string> param_texts;
    for (std::size_t p = 0; p < inst.params.size(); ++p) {
      const auto& slot = inst.params[p];
      ParamValue v = slot.literal;
      if (slot.bound) {
        bool found = false;
        if (known[slot.from.index])
          for (const auto& n : known[slot.from.index]->outputs[slot.from.port].numbers)
            if (n.name == slot.key) {
              const auto kind = inst.type->params[p].kind;
              v = kind == ParamKind::Float ? ParamValue(n.value)
                  : kind == ParamKind::Bool ? ParamValue(n.value != 0)
                                            : ParamValue(static_cast<std::int64_t>(std::llround(n.value)));
              found = true;
            }
        if (!found) waits.push_back(pipe.nodes[slot.from.index].id);
      }
      params.push_back(v);
      param_texts.push_back(param_text(v));
    }
    const std::string rkey = record_key(inst.id, inst.variants);
    const json* prev = rec.contains("nodes") && rec["nodes"].contains(rkey) ? &rec["nodes"][rkey] : nullptr;
    std::vector<std::string> why;
    if (!prev) why.push_back("never ran for this graph in this cache");
    else {
      if ((*prev)["type"] != inst.type->id) why.push_back("type changed: " + (*prev)["type"].get<std::string>() + " -> " + inst.type->id);
      else if ((*prev)["version"] != inst.type->version)
        why.push_back("node version changed: " + std::to_string((*prev)["version"].get<int>()) + " -> " + std::to_string(inst.type->version));
      for (std::size_t p = 0; p < params.size(); ++p) {
        const auto& name = inst.type->params[p].name;
        if (inst.params[p].bound && std::count(waits.begin(), waits.end(), pipe.nodes[inst.params[p].from.index].id)) continue;
        std::string old = prev->contains("params") && (*prev)["params"].contains(name) ? (*prev)["params"][name].get<std::string>() : "(unset)";
        if (old != param_texts[p]) why.push_back("param '" + name + "' changed: " + old + " -> " + param_texts[p]);
      }
      for (std::size_t p = 0; p < inst.inputs.size(); ++p) {
        const auto& s = inst.inputs[p];
        if (s.kind == Source::Kind::None || digests[p].empty()) continue;
        const auto& port = inst.type->inputs[p].name;
        std::string old = prev->contains("inputs") && (*prev)["inputs"].contains(port) ? (*prev)["inputs"][port].get<std::string>() : "";
        if (old != digests[p].hex())
          why.push_back("input '" + port + "' changed (" +
                        (s.kind == Source::Kind::GraphInput ? "graph input '" + pipe.inputs[s.index].name + "' file content"
                                                            : "output of '" + pipe.nodes[s.index].id + "'") + ")");
      }
    }
    if (!waits.empty()) {
      std::sort(waits.begin(), waits.end());
      waits.erase(std::unique(waits.begin(), waits.end()), waits.end());
      std::string w;
      for (const auto& x : waits) w += (w.empty() ? "" : ", ") + x;
      line.status = "maybe";
      line.reason = "waits for " + w + " (skipped if its new output equals the cached one)";
      for (const auto& y : why) line.reason += "; " + y;
    } else {
      Digest key = node_key(*inst.type, params, digests);
      std::string problem;
      if (auto entry = cache.lookup(key, &problem)) {
        known[i] = entry;
        line.status = "cached";
      } else {
        line.reason = why.empty() ? "cache entry missing (cleared or collected)" : why.front();
        for (std::size_t k = 1; k < why.size(); ++k) line.reason += "; " + why[k];
        if (!problem.empty()) line.reason += "; " + problem;
      }
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace mf
