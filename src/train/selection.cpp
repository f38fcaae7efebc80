#include "saga/train/selection.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"

namespace saga::train {

namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

double parse_number(const std::string& text, const std::string& what) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw error(what, " is '", text, "', not a finite number");
}

}  // namespace

std::map<int, ValidationRow> read_validation_rows(const std::string& path, bool* partial) {
  const std::string text = read_file(path, "training log");
  if (partial) *partial = false;
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines.push_back(line);
    }
  }
  if (lines.empty()) throw error("'", path, "' is empty: it is not a saga train log.csv");
  if (!text.empty() && text.back() != '\n' && lines.size() > 1) {
    lines.pop_back();  // a row still being written
    if (partial) *partial = true;
  }
  const std::vector<std::string> header = split_fields(lines.front());
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw error("'", path, "' has no column '", name, "': it is not a saga train log.csv");
    return static_cast<size_t>(it - header.begin());
  };
  const size_t epoch = column("epoch"), split = column("split"), loss = column("loss"),
               collision = column("collision_choice");
  // Each epoch's last validation row, read as text first: only the row that counts is parsed.
  std::map<int, std::pair<size_t, std::vector<std::string>>> last;
  for (size_t n = 1; n < lines.size(); ++n) {
    if (lines[n].empty()) continue;
    std::vector<std::string> f = split_fields(lines[n]);
    const std::string where = "'" + path + "' line " + std::to_string(n + 1);
    if (f.size() != header.size())
      throw error(where, " has ", f.size(), " fields, the header ", header.size(), " (saga train writes unquoted CSV)");
    if (f[split] != "val") continue;
    const double e = parse_number(f[epoch], where + "'s epoch");
    if (e < 0 || e != std::floor(e) || e > 1e6) throw error(where, "'s epoch is ", f[epoch], ", not an epoch number");
    last[static_cast<int>(e)] = {n + 1, std::move(f)};
  }
  std::map<int, ValidationRow> rows;
  for (const auto& [e, row] : last) {
    const std::string where = "'" + path + "' line " + std::to_string(row.first);
    if (row.second[collision].empty())
      throw error(where, " (epoch ", e, "'s validation) has no collision choice: its validation split had no "
                  "clearances to measure it (choose by --by flights, or validate on the map bank)");
    rows[e] = {parse_number(row.second[loss], where + "'s loss"),
               parse_number(row.second[collision], where + "'s collision_choice")};
  }
  return rows;
}

std::vector<EpochCandidate> kept_epochs(const std::string& run) {
  std::vector<EpochCandidate> out;
  for (const auto& entry : std::filesystem::directory_iterator(run)) {
    const std::string file = entry.path().filename().string();
    // epoch-<digits>.pt exactly, the number as the trainer prints it (%03d), a regular file.
    if (file.size() < 12 || file.rfind("epoch-", 0) != 0 || file.compare(file.size() - 3, 3, ".pt") != 0) continue;
    const std::string digits = file.substr(6, file.size() - 9);
    if (digits.size() > 7 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const int n = std::stoi(digits);
    char canonical[32];
    std::snprintf(canonical, sizeof canonical, "epoch-%03d.pt", n);
    if (n < 1 || file != canonical || !entry.is_regular_file()) continue;
    EpochCandidate c;
    c.epoch = n;
    c.name = file.substr(0, file.size() - 3);
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const EpochCandidate& a, const EpochCandidate& b) { return a.epoch < b.epoch; });
  return out;
}

size_t choose_epoch(const std::vector<EpochCandidate>& candidates, SelectBy by) {
  if (candidates.empty()) throw error("choose_epoch: no candidates");
  const auto better = [by](const EpochCandidate& x, const EpochCandidate& y) {
    if (by == SelectBy::kFlights && x.successes != y.successes) return x.successes > y.successes;
    if (x.val_collision != y.val_collision) return x.val_collision < y.val_collision;
    if (x.val_loss != y.val_loss) return x.val_loss < y.val_loss;
    return x.epoch > y.epoch;
  };
  size_t chosen = 0;
  for (size_t i = 1; i < candidates.size(); ++i)
    if (better(candidates[i], candidates[chosen])) chosen = i;
  return chosen;
}

namespace {
std::vector<double> mean_ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  for (size_t i = 0; i < v.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * static_cast<double>(i + j) + 1.0;
    i = j + 1;
  }
  return r;
}
}  // namespace

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw error("spearman: ", a.size(), " values against ", b.size());
  if (a.size() < 2) return NAN;
  const std::vector<double> ra = mean_ranks(a), rb = mean_ranks(b);
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += ra[i] / n, mb += rb[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : NAN;
}

}  // namespace saga::train
