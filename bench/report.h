// SPDX-License-Identifier: MIT
// What the bench prints and writes: the tables on stdout, CSV, JSON, and the gnuplot chart.
#pragma once

#include <string>
#include <vector>

#include "cases.h"

namespace vertexpipe::bench {

void printMachine(const Context& context);

// One table per section; `title` heads it.
void printMainTable(const std::string& title, const std::vector<const CaseResult*>& rows);
// Stage-cost rows: one line per stage label, one column per ISA (and the reference).
void printStageTable(const std::string& title, const std::vector<const CaseResult*>& rows);
void printSizeTable(const std::string& title, const std::vector<const CaseResult*>& rows);
void printThreadTable(const std::string& title, const std::vector<const CaseResult*>& rows);
// One line per vertex count, scene and ISA: both placements side by side and their ratio.
void printPlacementTable(const std::string& title, const std::vector<const CaseResult*>& rows);

// Each returns an empty string on success, else what went wrong.
std::string writeCsv(const std::string& path, const Context& context,
                     const std::vector<CaseResult>& results);
std::string writeJson(const std::string& path, const Context& context,
                      const std::vector<CaseResult>& results, const std::string& command_line);
// Throughput against the maximum texel error (1024-texel map) of each ISA and precision mode,
// one panel per workload of the main section, through gnuplot's pngcairo (or png) terminal.
std::string writePlot(const std::string& path, const Context& context,
                      const std::vector<CaseResult>& results);

}  // namespace vertexpipe::bench
