// `cohort collect`: every scalar of every done subject in one table, with n/mean/sd/min/max, and the
// subjects that failed or have not finished listed with their failing node and log.
#include "framework/cohort.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "framework/report.h"

namespace mf {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;  // the reports' order: scalars as the nodes declare them

namespace {

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string full(double v) { return param_text(v); }

struct Stats {
  int n = 0;
  double mean = 0, sd = 0, min = 0, max = 0;
};

// Two-pass mean and sample sd (n - 1); sd is 0 for a single subject.
Stats stats_of(const CohortTable& t, const std::string& column) {
  Stats s;
  std::vector<double> v;
  for (const auto& id : t.ids)
    if (auto it = t.values.at(id).find(column); it != t.values.at(id).end() && std::isfinite(it->second)) v.push_back(it->second);
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  s.min = s.max = v.front();
  for (double x : v) {
    s.mean += x;
    s.min = std::min(s.min, x);
    s.max = std::max(s.max, x);
  }
  s.mean /= s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
  }
  return s;
}

}  // namespace

CohortTable collect_cohort(const Cohort& cohort) {
  CohortTable t;
  std::set<std::string> seen;
  for (const auto& s : cohort_status(cohort)) {
    if (s.state != SubjectState::Done) {
      t.failures.push_back(s);
      continue;
    }
    const fs::path report = cohort.dir / s.id / "report.json";
    std::ifstream in(report);
    json j;
    try {
      j = json::parse(in);
    } catch (const std::exception& e) {
      SubjectStatus bad = s;
      bad.state = SubjectState::Failed;
      bad.error = "its report " + report.string() + " is unreadable: " + e.what();
      t.failures.push_back(bad);
      continue;
    }
    const bool several = j.value("variants", json::array()).size() > 1;
    auto& row = t.values[s.id];
    for (const auto& n : j.at("nodes")) {
      const auto status = n.value("status", "");
      if (status != "ran" && status != "cached") continue;
      std::vector<std::string> prefixes{""};
      if (several) {
        prefixes.clear();
        for (const auto& v : n.at("variants")) prefixes.push_back(v.get<std::string>() + "/");
      }
      for (auto it = n.at("scalars").begin(); it != n.at("scalars").end(); ++it)
        for (const auto& p : prefixes) {
          const std::string col = p + n.at("id").get<std::string>() + "." + it.key();
          if (seen.insert(col).second) t.columns.push_back(col);
          row[col] = it.value().at("value").is_number() ? it.value().at("value").get<double>() : std::nan("");
        }
    }
    t.ids.push_back(s.id);
  }
  return t;
}

std::string cohort_csv(const CohortTable& t) {
  std::ostringstream o;
  o << "id";
  for (const auto& c : t.columns) o << "," << csv_cell(c);
  o << "\n";
  for (const auto& id : t.ids) {
    o << csv_cell(id);
    for (const auto& c : t.columns) {
      o << ",";
      if (auto it = t.values.at(id).find(c); it != t.values.at(id).end()) o << full(it->second);
    }
    o << "\n";
  }
  return o.str();
}

std::string cohort_summary_csv(const CohortTable& t) {
  std::vector<Stats> st;
  for (const auto& c : t.columns) st.push_back(stats_of(t, c));
  std::ostringstream o;
  o << "statistic";
  for (const auto& c : t.columns) o << "," << csv_cell(c);
  o << "\n";
  const char* names[] = {"n", "mean", "sd", "min", "max"};
  for (int k = 0; k < 5; ++k) {
    o << names[k];
    for (const auto& s : st) {
      o << ",";
      if (k == 0) o << s.n;
      else if (s.n > 0) o << full(k == 1 ? s.mean : k == 2 ? s.sd : k == 3 ? s.min : s.max);
    }
    o << "\n";
  }
  return o.str();
}

std::string cohort_markdown(const CohortTable& t) {
  std::ostringstream o;
  o << t.ids.size() << " subjects done";
  if (!t.failures.empty()) o << ", " << t.failures.size() << " not (listed below)";
  o << "\n\n";
  if (!t.ids.empty()) {
    o << "| id |";
    for (const auto& c : t.columns) o << " " << c << " |";
    o << "\n|---|";
    for (std::size_t i = 0; i < t.columns.size(); ++i) o << "---:|";
    o << "\n";
    for (const auto& id : t.ids) {
      o << "| " << id << " |";
      for (const auto& c : t.columns) {
        auto it = t.values.at(id).find(c);
        o << " " << (it == t.values.at(id).end() ? "" : significant(it->second)) << " |";
      }
      o << "\n";
    }
    std::vector<Stats> st;
    for (const auto& c : t.columns) st.push_back(stats_of(t, c));
    const char* names[] = {"mean", "sd", "min", "max"};
    for (int k = 0; k < 4; ++k) {
      o << "| **" << names[k] << "** |";
      for (const auto& s : st) {
        const double v = k == 0 ? s.mean : k == 1 ? s.sd : k == 2 ? s.min : s.max;
        o << " " << (s.n > 0 ? significant(v) : "") << " |";
      }
      o << "\n";
    }
  }
  if (!t.failures.empty()) {
    o << "\n## Not done\n\n";
    for (const auto& f : t.failures) {
      o << "- " << f.id << ": " << subject_state_name(f.state);
      if (!f.failed_node.empty()) o << " at node '" << f.failed_node << "' (" << f.failed_type << ")";
      if (!f.error.empty()) o << ": " << f.error.substr(0, f.error.find('\n'));
      if (f.state == SubjectState::Failed) o << " (log: " << f.log.string() << ")";
      o << "\n";
    }
  }
  return o.str();
}

std::string write_cohort_tables(const Cohort& cohort, const CohortTable& table) {
  const auto md = cohort_markdown(table);
  write_text_file(cohort.dir / "cohort.csv", cohort_csv(table));
  write_text_file(cohort.dir / "cohort_summary.csv", cohort_summary_csv(table));
  write_text_file(cohort.dir / "cohort.md", md);
  return md;
}

}  // namespace mf
