// SPDX-License-Identifier: MIT
#include "report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

namespace vertexpipe::bench {
namespace {

std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, v);
  return s;
}
std::string sci(double v) {
  if (std::isnan(v)) return "-";
  char s[32];
  std::snprintf(s, sizeof s, "%.1e", v);
  return s;
}
std::string ratio(double v) { return v > 0 ? fixed(v, v < 10 ? 2 : 1) + "x" : "-"; }
std::string mib(double bytes) {
  if (bytes <= 0) return "?";
  return bytes >= 1 << 20 ? fixed(bytes / (1 << 20), 1) + " MiB" : fixed(bytes / 1024, 0) + " KiB";
}

std::string checkText(const CaseResult& r) {
  if (!r.ran) return "n/a: " + r.error;
  return r.accuracy.passed ? "ok" : "FAIL " + r.accuracy.failure;
}

double nanIfZero(double v) { return v > 0 ? v : std::nan(""); }

}  // namespace

void printMachine(const Context& c) {
  const Machine& m = c.machine;
  std::string isas;
  for (const std::string& i : m.isas) isas += (isas.empty() ? "" : " ") + i;
  std::printf("machine : %s, %d CPUs, L2 %s, L3 %s (per instance), %s\n", m.cpu_model.c_str(),
              m.online_cpus, mib(static_cast<double>(m.l2_bytes)).c_str(),
              m.l3_bytes != 0 ? mib(static_cast<double>(m.l3_bytes)).c_str() : "? (assumed 32 MiB)",
              m.os.c_str());
  std::printf("build   : %s, %s\n", m.compiler.c_str(), m.flags.c_str());
  std::printf("isas    : %s; clock %s; %s; %s\n", isas.c_str(), m.clock.c_str(), m.pinning.c_str(),
              m.date_utc.c_str());
  const Roofline& r = c.roofline;
  std::printf(
      "roofline: memory read %.1f GB/s, triad %.1f GB/s, triad non-temporal %.1f GB/s "
      "(%s arrays, %s)\n",
      r.read_bytes_per_second * 1e-9, r.triad_bytes_per_second * 1e-9,
      r.triad_nt_bytes_per_second * 1e-9, mib(static_cast<double>(r.array_bytes)).c_str(),
      isaName(r.stream_isa));
  std::printf("          peak of one core:");
  for (const IsaPeak& p : r.peaks)
    std::printf(" %s %.1f G%s/s", isaName(p.isa), p.lane_ops_per_second * 1e-9, p.op.c_str());
  std::printf("\n");
}

void printMainTable(const std::string& title, const std::vector<const CaseResult*>& rows) {
  std::printf("\n== %s\n", title.c_str());
  std::printf("%-9s %-13s %8s %8s %7s %7s %7s %-7s %6s %8s %8s %8s %8s  %s\n", "isa", "precision",
              "ns/vtx", "Mvtx/s", "GB/s", "x ref", "x naive", "roof", "%roof", "pos.rel", "nrm.rad",
              "uv", "tex@1024", "check");
  for (const CaseResult* r : rows) {
    if (!r->ran) {
      std::printf("%-9s %-13s %s\n", r->isa.c_str(), r->precision.c_str(), checkText(*r).c_str());
      continue;
    }
    const Accuracy& a = r->accuracy;
    std::printf("%-9s %-13s %8s %8s %7s %7s %7s %-7s %6s %8s %8s %8s %8s  %s\n", r->isa.c_str(),
                r->precision.c_str(), fixed(r->ns_per_vertex, 2).c_str(), fixed(r->mvps, 1).c_str(),
                fixed(r->gbps, 1).c_str(), ratio(r->speedup_reference).c_str(),
                ratio(r->speedup_naive).c_str(), r->bound.c_str(),
                fixed(r->roof_percent, 1).c_str(), sci(a.position_rel).c_str(),
                sci(a.normal_angle).c_str(), sci(a.uv).c_str(), sci(a.texels_1024).c_str(),
                checkText(*r).c_str());
  }
}

void printStageTable(const std::string& title, const std::vector<const CaseResult*>& rows) {
  std::printf("\n== %s\n", title.c_str());
  std::vector<std::string> labels, columns;
  std::map<std::pair<std::string, std::string>, const CaseResult*> cell;
  for (const CaseResult* r : rows) {
    if (std::find(labels.begin(), labels.end(), r->spec.label) == labels.end())
      labels.push_back(r->spec.label);
    if (std::find(columns.begin(), columns.end(), r->isa) == columns.end())
      columns.push_back(r->isa);
    cell[{r->spec.label, r->isa}] = r;
  }
  std::printf("%-34s", "stage  (M vertices/s, ns/vertex)");
  for (const std::string& c : columns) std::printf(" %17s", c.c_str());
  std::printf("  %s\n", "tex@1024 (best isa)");
  for (const std::string& l : labels) {
    std::printf("%-34s", l.c_str());
    std::string check = "ok", texels = "-";
    for (const std::string& c : columns) {
      const auto it = cell.find({l, c});
      if (it == cell.end()) {
        std::printf(" %17s", "-");
        continue;
      }
      if (!it->second->ran) {
        std::printf(" %17s", "n/a");
        if (it->second->spec.kernel == Kernel::kPlan) check = "n/a: " + it->second->error;
        continue;
      }
      const CaseResult& r = *it->second;
      std::printf(" %9s (%5s)", fixed(r.mvps, 1).c_str(), fixed(r.ns_per_vertex, 2).c_str());
      if (!r.accuracy.passed) check = "FAIL " + r.isa + ": " + r.accuracy.failure;
      if (r.spec.kernel == Kernel::kPlan) texels = sci(r.accuracy.texels_1024);
    }
    std::printf("  %8s  %s\n", texels.c_str(), check.c_str());
  }
}

void printSizeTable(const std::string& title, const std::vector<const CaseResult*>& rows) {
  std::printf("\n== %s\n", title.c_str());
  std::printf("%10s %12s %9s %8s %8s %7s %-8s %6s  %s\n", "vertices", "working set", "isa",
              "ns/vtx", "Mvtx/s", "GB/s", "roof", "%roof", "check");
  for (const CaseResult* r : rows) {
    if (!r->ran) {
      std::printf("%10zu %s\n", r->vertices, checkText(*r).c_str());
      continue;
    }
    std::printf("%10zu %12s %9s %8s %8s %7s %-8s %6s  %s\n", r->vertices,
                mib(r->bytes_per_vertex * static_cast<double>(r->vertices)).c_str(), r->isa.c_str(),
                fixed(r->ns_per_vertex, 2).c_str(), fixed(r->mvps, 1).c_str(),
                fixed(r->gbps, 1).c_str(), r->bound.c_str(), fixed(r->roof_percent, 1).c_str(),
                checkText(*r).c_str());
  }
}

void printThreadTable(const std::string& title, const std::vector<const CaseResult*>& rows) {
  std::printf("\n== %s\n", title.c_str());
  std::printf("%10s %8s %8s %8s %7s %9s %11s  %s\n", "vertices", "threads", "ns/vtx", "Mvtx/s",
              "GB/s", "scaling", "efficiency", "check");
  std::map<size_t, double> single;  // vertices -> 1-thread Mvtx/s
  for (const CaseResult* r : rows)
    if (r->ran && r->spec.threads == 1) single[r->vertices] = r->mvps;
  for (const CaseResult* r : rows) {
    if (!r->ran) {
      std::printf("%10zu %8zu %s\n", r->vertices, r->spec.threads, checkText(*r).c_str());
      continue;
    }
    const double base = single.count(r->vertices) ? single[r->vertices] : 0.0;
    const double scaling = base > 0 ? r->mvps / base : std::nan("");
    std::printf("%10zu %8zu %8s %8s %7s %9s %10s%%  %s\n", r->vertices, r->spec.threads,
                fixed(r->ns_per_vertex, 2).c_str(), fixed(r->mvps, 1).c_str(),
                fixed(r->gbps, 1).c_str(), ratio(scaling).c_str(),
                fixed(100.0 * scaling / static_cast<double>(r->spec.threads), 0).c_str(),
                checkText(*r).c_str());
  }
}

void printPlacementTable(const std::string& title, const std::vector<const CaseResult*>& rows) {
  std::printf("\n== %s\n", title.c_str());
  std::printf("%10s %-24s %9s %16s %17s %10s %13s  %s\n", "vertices", "scene", "isa",
              "separate Mvtx/s", "staggered Mvtx/s", "stag/sep", "page offsets", "check");
  // Rows come in pairs of one group: separate, then staggered.
  std::vector<std::string> groups;
  std::map<std::string, std::pair<const CaseResult*, const CaseResult*>> pairs;
  for (const CaseResult* r : rows) {
    if (!pairs.count(r->spec.group)) groups.push_back(r->spec.group);
    auto& pair = pairs[r->spec.group];
    (r->spec.placement == Placement::kSeparate ? pair.first : pair.second) = r;
  }
  for (const std::string& g : groups) {
    const CaseResult* separate = pairs[g].first;
    const CaseResult* staggered = pairs[g].second;
    const CaseResult* any = separate != nullptr ? separate : staggered;
    auto mvps = [](const CaseResult* r) {
      return r != nullptr && r->ran ? fixed(r->mvps, 1) : std::string("-");
    };
    auto offsets = [](const CaseResult* r) {
      return r != nullptr && r->ran ? std::to_string(r->page_offsets) : std::string("-");
    };
    const bool both =
        separate != nullptr && staggered != nullptr && separate->ran && staggered->ran;
    std::string check = "ok";
    for (const CaseResult* r : {separate, staggered})
      if (r != nullptr && !r->passed())
        check = std::string(placementName(r->spec.placement)) + ": " + checkText(*r);
    std::printf("%10zu %-24s %9s %16s %17s %10s %13s  %s\n", any->vertices, any->spec.label.c_str(),
                any->isa.c_str(), mvps(separate).c_str(), mvps(staggered).c_str(),
                both ? ratio(staggered->mvps / separate->mvps).c_str() : "-",
                (offsets(separate) + " / " + offsets(staggered)).c_str(), check.c_str());
  }
}

std::string writeCsv(const std::string& path, const Context& c,
                     const std::vector<CaseResult>& results) {
  std::ofstream out(path);
  if (!out) return "cannot open " + path + " for writing";
  const Machine& m = c.machine;
  std::string isas;
  for (const std::string& i : m.isas) isas += (isas.empty() ? "" : " ") + i;
  // Machine and roofline as comment lines, so every row stays one case.
  out << "# cpu: " << m.cpu_model << "\n# os: " << m.os << "\n# isas: " << isas
      << "\n# compiler: " << m.compiler << "\n# flags: " << m.flags << "\n# date: " << m.date_utc
      << "\n# clock: " << m.clock << "\n# pinning: " << m.pinning << "\n# l2_bytes: " << m.l2_bytes
      << "\n# l3_bytes: " << m.l3_bytes
      << "\n# read_gbps: " << c.roofline.read_bytes_per_second * 1e-9
      << "\n# triad_gbps: " << c.roofline.triad_bytes_per_second * 1e-9
      << "\n# triad_nt_gbps: " << c.roofline.triad_nt_bytes_per_second * 1e-9 << "\n";
  for (const IsaPeak& p : c.roofline.peaks)
    out << "# peak_" << isaName(p.isa) << "_gops: " << p.lane_ops_per_second * 1e-9 << "\n";
  out << "section,group,label,workload,kernel,isa,precision,stages,vertices,threads,ran,"
         "median_s,mad_s,min_s,max_s,samples,runs_per_sample,ns_per_vertex,mvertices_per_s,"
         "bytes_per_vertex,gb_per_s,speedup_reference,speedup_naive,ops_per_vertex,bound,"
         "roof_mvertices_per_s,roof_percent,position_rel_max,normal_angle_max,"
         "reflection_angle_max,uv_max,uv_p999,texels1024_max,checksum,passed,failure,"
         "placement,page_offsets\n";
  auto quoted = [](std::string s) {
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  out.precision(9);
  for (const CaseResult& r : results) {
    const Accuracy& a = r.accuracy;
    out << r.spec.section << ',' << quoted(r.spec.group) << ',' << quoted(r.spec.label) << ','
        << quoted(r.workload) << ',' << kernelName(r.spec.kernel) << ',' << r.isa << ','
        << r.precision << ',' << quoted(r.stages) << ',' << r.vertices << ',' << r.spec.threads
        << ',' << r.ran << ',' << r.timing.median << ',' << r.timing.mad << ',' << r.timing.min
        << ',' << r.timing.max << ',' << r.timing.samples << ',' << r.timing.runs_per_sample << ','
        << r.ns_per_vertex << ',' << r.mvps << ',' << r.bytes_per_vertex << ',' << r.gbps << ','
        << r.speedup_reference << ',' << r.speedup_naive << ',' << r.ops_per_vertex << ','
        << r.bound << ',' << r.roof_mvps << ',' << r.roof_percent << ',' << a.position_rel << ','
        << a.normal_angle << ',' << a.direction_angle << ',' << a.uv << ','
        << (a.errors.has_texcoord ? a.errors.texcoord.uv.p999 : std::nan("")) << ','
        << a.texels_1024 << ',' << r.checksum << ',' << r.passed() << ','
        << quoted(r.ran ? a.failure : r.error) << ',' << placementName(r.spec.placement) << ','
        << r.page_offsets << '\n';
  }
  return out ? std::string() : "error writing " + path;
}

std::string writeJson(const std::string& path, const Context& c,
                      const std::vector<CaseResult>& results, const std::string& command_line) {
  using nlohmann::json;
  const Machine& m = c.machine;
  // NaN is not JSON: absent figures become null.
  auto value = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json doc;
  doc["command"] = command_line;
  doc["machine"] = {{"cpu", m.cpu_model},
                    {"os", m.os},
                    {"online_cpus", m.online_cpus},
                    {"isas", m.isas},
                    {"l1d_bytes", m.l1d_bytes},
                    {"l2_bytes", m.l2_bytes},
                    {"l3_bytes", m.l3_bytes},
                    {"compiler", m.compiler},
                    {"flags", m.flags},
                    {"date", m.date_utc},
                    {"clock", m.clock},
                    {"pinning", m.pinning}};
  json peaks = json::array();
  for (const IsaPeak& p : c.roofline.peaks)
    peaks.push_back({{"isa", isaName(p.isa)},
                     {"lanes", p.lanes},
                     {"op", p.op},
                     {"lane_ops_per_second", p.lane_ops_per_second}});
  doc["roofline"] = {{"read_bytes_per_second", c.roofline.read_bytes_per_second},
                     {"triad_bytes_per_second", c.roofline.triad_bytes_per_second},
                     {"triad_nt_bytes_per_second", c.roofline.triad_nt_bytes_per_second},
                     {"array_bytes", c.roofline.array_bytes},
                     {"stream_isa", isaName(c.roofline.stream_isa)},
                     {"peaks", peaks}};
  json cases = json::array();
  bool all_passed = true;
  for (const CaseResult& r : results) {
    all_passed = all_passed && (r.passed() || !r.ran);
    const Accuracy& a = r.accuracy;
    json j = {{"section", r.spec.section},
              {"group", r.spec.group},
              {"label", r.spec.label},
              {"workload", r.workload},
              {"kernel", kernelName(r.spec.kernel)},
              {"isa", r.isa},
              {"precision", r.precision},
              {"stages", r.stages},
              {"vertices", r.vertices},
              {"threads", r.spec.threads},
              {"placement", placementName(r.spec.placement)},
              {"page_offsets", r.page_offsets},
              {"ran", r.ran},
              {"error", r.error}};
    if (r.ran) {
      j["timing"] = {{"median_s", r.timing.median},
                     {"mad_s", r.timing.mad},
                     {"min_s", r.timing.min},
                     {"max_s", r.timing.max},
                     {"samples", r.timing.samples},
                     {"runs_per_sample", r.timing.runs_per_sample},
                     {"total_s", r.timing.total_seconds}};
      j["ns_per_vertex"] = r.ns_per_vertex;
      j["mvertices_per_s"] = r.mvps;
      j["bytes_per_vertex"] = r.bytes_per_vertex;
      j["gb_per_s"] = r.gbps;
      j["speedup_reference"] = value(nanIfZero(r.speedup_reference));
      j["speedup_naive"] = value(nanIfZero(r.speedup_naive));
      j["ops_per_vertex"] = r.ops_per_vertex;
      j["roofline"] = {
          {"bound", r.bound}, {"mvertices_per_s", r.roof_mvps}, {"percent", r.roof_percent}};
      json acc = {{"position_rel_max", value(a.position_rel)},
                  {"normal_angle_max", value(a.normal_angle)},
                  {"reflection_angle_max", value(a.direction_angle)},
                  {"uv_max", value(a.uv)},
                  {"texels1024_max", value(a.texels_1024)}};
      if (a.errors.has_texcoord) {
        acc["uv_p999"] = value(a.errors.texcoord.uv.p999);
        acc["texels2048_max"] = value(a.errors.texcoord.texels(metrics::kLargeMapTexels).max);
      }
      if (a.errors.has_normal) acc["normal_length_max"] = value(a.errors.normal.length.max);
      j["accuracy"] = acc;
      j["checksum"] = r.checksum;
      j["passed"] = r.passed();
      j["failure"] = a.failure;
    }
    cases.push_back(j);
  }
  doc["cases"] = cases;
  doc["passed"] = all_passed;
  std::ofstream out(path);
  if (!out) return "cannot open " + path + " for writing";
  out << doc.dump(2) << '\n';
  return out ? std::string() : "error writing " + path;
}

std::string writePlot(const std::string& path, const Context& c,
                      const std::vector<CaseResult>& results) {
  std::vector<std::string> workloads;
  for (const CaseResult& r : results)
    if (r.spec.section == "main" && r.ran &&
        std::find(workloads.begin(), workloads.end(), r.workload) == workloads.end())
      workloads.push_back(r.workload);
  if (workloads.empty()) return "no main-table cases to plot";

  std::string script;
  auto add = [&script](const std::string& s) { script += s + "\n"; };
  // Texel errors of 0 (or below a millionth) sit on the axis floor instead of vanishing.
  auto texels = [](const CaseResult& r) {
    return std::max(std::isnan(r.accuracy.texels_1024) ? 0.0 : r.accuracy.texels_1024, 1e-6);
  };
  const char* kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#555555"};
  std::vector<std::string> series;  // isa names in first-seen order
  for (const CaseResult& r : results)
    if (r.spec.section == "main" && r.ran &&
        std::find(series.begin(), series.end(), r.isa) == series.end())
      series.push_back(r.isa);

  int block = 0;
  std::vector<std::vector<std::pair<std::string, int>>> plots(workloads.size());
  for (size_t w = 0; w < workloads.size(); ++w) {
    for (size_t s = 0; s < series.size(); ++s) {
      std::vector<const CaseResult*> points;
      for (const CaseResult& r : results)
        if (r.spec.section == "main" && r.ran && r.workload == workloads[w] && r.isa == series[s])
          points.push_back(&r);
      if (points.empty()) continue;
      std::sort(points.begin(), points.end(),
                [&](const CaseResult* a, const CaseResult* b) { return texels(*a) < texels(*b); });
      const std::string name = "$d" + std::to_string(block++);
      add(name + " << EOD");
      for (const CaseResult* p : points) {
        char line[160];
        std::snprintf(line, sizeof line, "%.6g %.6g \"%s\"", texels(*p), p->mvps,
                      p->precision.c_str());
        add(line);
      }
      add("EOD");
      plots[w].emplace_back(name, static_cast<int>(s));
    }
  }
  add("set terminal pngcairo size 1400,620 font 'DejaVu Sans,11' noenhanced");
  add("set output '" + path + "'");
  add("set multiplot layout 1," + std::to_string(workloads.size()) + " title '" +
      "vertexpipe: throughput vs. accuracy, one core, " + c.machine.cpu_model + " (" +
      c.machine.date_utc.substr(0, 10) + ")'");
  add("set logscale xy");
  add("set format x '%g'");
  add("set grid xtics ytics mxtics mytics lc rgb '#dddddd'");
  add("set xlabel 'max texture-coordinate error vs. double reference (texels of a 1024 map)'");
  add("set ylabel 'million vertices per second'");
  add("set key bottom left box opaque");
  for (size_t w = 0; w < workloads.size(); ++w) {
    add("set title '" + workloads[w] + "'");
    std::string cmd = "plot ";
    for (size_t i = 0; i < plots[w].size(); ++i) {
      const auto& [name, s] = plots[w][i];
      const std::string colour = kColours[static_cast<size_t>(s) % 6];
      if (i > 0) cmd += ", ";
      cmd += name + " using 1:2 with linespoints pt 7 ps 1.3 lw 2 lc rgb '" + colour + "' title '" +
             series[static_cast<size_t>(s)] + "', " + name +
             " using 1:2:3 with labels offset 0.8,0.6 left font ',9' tc rgb '" + colour +
             "' notitle";
    }
    add(cmd);
  }
  add("unset multiplot");

  FILE* gnuplot = popen("gnuplot 2>&1", "w");
  if (gnuplot == nullptr) return "cannot start gnuplot (install gnuplot-nox)";
  std::fwrite(script.data(), 1, script.size(), gnuplot);
  const int status = pclose(gnuplot);
  if (status != 0) return "gnuplot failed (exit status " + std::to_string(status) + ")";
  std::ifstream check(path);
  return check ? std::string() : "gnuplot wrote no " + path;
}

}  // namespace vertexpipe::bench
