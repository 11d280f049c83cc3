// SPDX-License-Identifier: MIT
// vertexpipe-accuracy: produces every measured table of docs/accuracy.md, and its error map.
//
//   vertexpipe-accuracy                                  all tables, markdown on stdout
//   vertexpipe-accuracy --section spheremap              one table
//   vertexpipe-accuracy --update docs/accuracy.md --error-map docs/images/error-map.png
//                                                        rewrite the doc's tables in place
//
// --update replaces what sits between <!-- vertexpipe-accuracy:begin NAME --> and
// <!-- vertexpipe-accuracy:end NAME --> for each section NAME, so the prose around the tables
// stays hand-written and the numbers never are.
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "measure.h"
#include "spheremap_methods.h"
#include "trade.h"

namespace vertexpipe::accuracy_tool {
namespace {

const std::vector<std::string> kSections = {"trade-summary", "trade-torus",    "trade-skinned",
                                            "trade-sweep",   "trade-tangents", "spheremap"};

struct Options {
  std::vector<std::string> sections;
  std::string output;
  std::string update;
  std::string error_map;
  size_t vertices = 100000;
  TimingOptions timing;
};

std::string beginMarker(const std::string& name) {
  return "<!-- vertexpipe-accuracy:begin " + name + " -->";
}
std::string endMarker(const std::string& name) {
  return "<!-- vertexpipe-accuracy:end " + name + " -->";
}

// The command that regenerates one section, written above its table.
std::string commandLine(const Options& o, const std::string& section) {
  std::string c = "vertexpipe-accuracy --section " + section;
  if (o.vertices != 100000) c += " --vertices " + std::to_string(o.vertices);
  if (o.timing.samples != TimingOptions{}.samples)
    c += " --samples " + std::to_string(o.timing.samples);
  if (section == "spheremap" && !o.error_map.empty()) c += " --error-map " + o.error_map;
  return c;
}

class Generator {
 public:
  explicit Generator(const Options& o) : options_(o) {}

  bool section(const std::string& name, std::string* markdown, std::string* error) {
    std::string body;
    if (name == "spheremap") {
      if (!spheremap(&body, error)) return false;
    } else if (name == "trade-summary") {
      const std::vector<TradeRow>* torus = trade("torus", error);
      const std::vector<TradeRow>* skinned = torus ? trade("skinned", error) : nullptr;
      const std::vector<TradeRow>* sweep = skinned ? trade("sweep", error) : nullptr;
      if (sweep == nullptr) return false;
      body = tradeSummaryTable({*torus, *skinned, *sweep}, *skinned);
    } else {
      const std::vector<TradeRow>* rows = trade(name.substr(std::string("trade-").size()), error);
      if (rows == nullptr) return false;
      body = name == "trade-tangents" ? tangentTable(*rows) : tradeTable(*rows);
    }
    *markdown = "Command: `" + commandLine(options_, name) + "`  \nMachine: " + machineLine() +
                "\n\n" + body;
    return true;
  }

 private:
  // Measures one workload ("torus", "skinned", "sweep" or "tangents") once; later calls reuse
  // the rows.
  const std::vector<TradeRow>* trade(const std::string& workload, std::string* error) {
    auto found = rows_.find(workload);
    if (found != rows_.end()) return &found->second;
    const meshdata::Workload w = workload == "torus"     ? meshdata::defaultTorusScene()
                                 : workload == "skinned" ? meshdata::skinnedScene(options_.vertices)
                                 : workload == "tangents" ? morphTangentWorkload(options_.vertices)
                                                          : sweepWorkload(options_.vertices);
    std::fprintf(stderr, "vertexpipe-accuracy: measuring %s (%zu vertices)\n", w.name.c_str(),
                 w.mesh.vertexCount());
    std::vector<TradeRow> rows;
    if (!measureTrade(w, options_.timing, &rows, error)) return nullptr;
    return &rows_.emplace(workload, std::move(rows)).first->second;
  }

  bool spheremap(std::string* body, std::string* error) {
    std::fprintf(stderr, "vertexpipe-accuracy: comparing the sphere-map methods\n");
    SphereComparison c;
    const Isa best = supportedIsas().back();
    if (!compareSphereMethods(best, Precision::kRefined, options_.vertices, options_.timing, &c,
                              error)) {
      return false;
    }
    if (!options_.error_map.empty() && !writeErrorMap(c, options_.error_map, error)) return false;
    char note[400];
    std::snprintf(note, sizeof note,
                  "Errors: %s, %s precision, against the exact sphere map in double; orthogonal "
                  "viewer over %zu texel centres of a 1024 map's disc, local viewer over %zu "
                  "visible points of a unit sphere 4 units away. Speeds: median of %d samples on "
                  "the synthetic skinned mesh (%zu vertices, full pipeline, local viewer), %s.\n\n",
                  isaName(best), precisionName(c.precision), c.orthogonal_samples, c.local_samples,
                  options_.timing.samples, c.timing_vertices, isaName(best));
    *body = note + sphereMethodsTable(c);
    return true;
  }

  const Options& options_;
  std::map<std::string, std::vector<TradeRow>> rows_;
};

bool replaceSections(const std::string& path, const std::map<std::string, std::string>& tables,
                     std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot read";
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string doc = buffer.str();
  for (const auto& [name, table] : tables) {
    const size_t begin = doc.find(beginMarker(name));
    const size_t end = doc.find(endMarker(name));
    if (begin == std::string::npos || end == std::string::npos || end < begin) {
      *error = path + ": no " + beginMarker(name) + " ... " + endMarker(name) + " block";
      return false;
    }
    const size_t from = begin + beginMarker(name).size();
    doc.replace(from, end - from, "\n" + table + "\n");
  }
  std::ofstream out(path);
  out << doc;
  if (!out) {
    *error = path + ": cannot write";
    return false;
  }
  return true;
}

int run(const Options& o) {
  Generator generator(o);
  std::map<std::string, std::string> tables;
  std::string all;
  for (const std::string& name : o.sections.empty() ? kSections : o.sections) {
    std::string markdown, error;
    if (!generator.section(name, &markdown, &error)) {
      std::fprintf(stderr, "vertexpipe-accuracy: %s: %s\n", name.c_str(), error.c_str());
      return 1;
    }
    tables[name] = markdown;
    all += "### " + name + "\n\n" + markdown + "\n";
  }
  std::string error;
  if (!o.update.empty()) {
    if (!replaceSections(o.update, tables, &error)) {
      std::fprintf(stderr, "vertexpipe-accuracy: %s\n", error.c_str());
      return 1;
    }
    std::fprintf(stderr, "vertexpipe-accuracy: updated %zu tables in %s\n", tables.size(),
                 o.update.c_str());
  }
  if (!o.output.empty()) {
    std::ofstream out(o.output);
    out << all;
    if (!out) {
      std::fprintf(stderr, "vertexpipe-accuracy: %s: cannot write\n", o.output.c_str());
      return 1;
    }
  } else if (o.update.empty()) {
    std::fputs(all.c_str(), stdout);
  }
  return 0;
}

}  // namespace
}  // namespace vertexpipe::accuracy_tool

int main(int argc, char** argv) {
  using vertexpipe::accuracy_tool::kSections;
  vertexpipe::accuracy_tool::Options o;
  CLI::App app{
      "vertexpipe-accuracy: error of every precision mode x ISA against the double reference, "
      "and the sphere-map methods compared (the tables of docs/accuracy.md)"};
  app.add_option("--section", o.sections, "Tables to produce (default: all)")
      ->check(CLI::IsMember(kSections));
  app.add_option("--output,-o", o.output, "Write the markdown to FILE instead of stdout");
  app.add_option("--update", o.update,
                 "Replace the tables between the vertexpipe-accuracy markers in FILE "
                 "(docs/accuracy.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--error-map", o.error_map, "Write the sphere-map error map PNG to FILE");
  app.add_option("--vertices", o.vertices, "Vertices of the skinned mesh and of the random sweep")
      ->check(CLI::Range(size_t{1000}, size_t{100000000}));
  app.add_option("--samples", o.timing.samples, "Timing samples per measurement (median)")
      ->check(CLI::Range(1, 1001));
  CLI11_PARSE(app, argc, argv);
  return vertexpipe::accuracy_tool::run(o);
}
