#include "gait_classify_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "gait/gait_phase_classifier.hpp"

namespace exo::sim {
namespace {

// Input CSV: '#' comment lines and blank lines are skipped; the first other line is the header;
// the first column is time in seconds; every other column is a load or pressure reading.
struct LoadTable {
  std::vector<std::string> header;
  std::vector<std::string> time_text;  // verbatim, echoed in the output
  std::vector<double> time_s;
  std::vector<std::vector<double>> columns;  // per header column (index 0 = time)
};

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return text;
}

LoadTable read_table(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw InputError("cannot open input file '" + path + "'");
  LoadTable table;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(file, line)) {
    ++line_number;
    const std::string content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    if (table.header.empty()) {
      table.header = split_fields(content);
      if (table.header.size() < 2) {
        throw InputError(path + ":" + std::to_string(line_number) +
                         ": header needs a time column and at least one load column");
      }
      table.columns.resize(table.header.size());
      continue;
    }
    const auto fields = split_fields(content);
    if (fields.size() != table.header.size()) {
      throw InputError(path + ":" + std::to_string(line_number) + ": expected " +
                       std::to_string(table.header.size()) + " fields, found " +
                       std::to_string(fields.size()));
    }
    for (std::size_t c = 0; c < fields.size(); ++c) {
      char* end = nullptr;
      const double value = std::strtod(fields[c].c_str(), &end);
      if (fields[c].empty() || end != fields[c].c_str() + fields[c].size() ||
          !std::isfinite(value)) {
        throw InputError(path + ":" + std::to_string(line_number) + ": column '" + table.header[c] +
                         "': '" + fields[c] + "' is not a number");
      }
      table.columns[c].push_back(value);
    }
    const double time = table.columns[0].back();
    if (!table.time_s.empty() && !(time > table.time_s.back())) {
      throw InputError(path + ":" + std::to_string(line_number) + ": time " + fields[0] +
                       " s does not increase");
    }
    table.time_s.push_back(time);
    table.time_text.push_back(fields[0]);
  }
  if (table.header.empty()) throw InputError(path + ": no header line");
  return table;
}

// Foot of a --column name: "left" anywhere or an "l_"/"l-" prefix = left, likewise right.
enum class FootFromName { left, right, unclear };
FootFromName foot_from_name(const std::string& name) {
  const std::string lower = lowercase(name);
  const auto has_prefix = [&](const char* prefix) { return lower.rfind(prefix, 0) == 0; };
  const bool left = lower.find("left") != std::string::npos || has_prefix("l_") || has_prefix("l-");
  const bool right =
      lower.find("right") != std::string::npos || has_prefix("r_") || has_prefix("r-");
  if (left == right) return FootFromName::unclear;
  return left ? FootFromName::left : FootFromName::right;
}

std::size_t column_index(const LoadTable& table, const std::string& name) {
  for (std::size_t c = 1; c < table.header.size(); ++c) {
    if (table.header[c] == name) return c;
  }
  std::string available;
  for (std::size_t c = 1; c < table.header.size(); ++c) {
    available += (c > 1 ? ", " : "") + table.header[c];
  }
  throw InputError("no column '" + name + "' in the input (load columns: " + available + ")");
}

int run(const std::string& input, const std::vector<std::string>& columns,
        std::vector<std::string> left_columns, std::vector<std::string> right_columns) {
  for (const auto& name : columns) {
    switch (foot_from_name(name)) {
      case FootFromName::left:
        left_columns.push_back(name);
        break;
      case FootFromName::right:
        right_columns.push_back(name);
        break;
      case FootFromName::unclear:
        throw InputError("cannot tell which foot column '" + name +
                         "' belongs to; use --left-column or --right-column");
    }
  }
  if (left_columns.empty() && right_columns.empty()) {
    left_columns.push_back("left");
    right_columns.push_back("right");
  }
  if (left_columns.empty() || right_columns.empty()) {
    throw InputError(std::string("no column for the ") + (left_columns.empty() ? "left" : "right") +
                     " foot");
  }
  if (left_columns.size() != right_columns.size()) {
    throw InputError("the feet need the same number of cells (left " +
                     std::to_string(left_columns.size()) + ", right " +
                     std::to_string(right_columns.size()) + ")");
  }
  if (left_columns.size() > gait::kMaxCellsPerFoot) {
    throw InputError("at most " + std::to_string(gait::kMaxCellsPerFoot) + " columns per foot");
  }

  const LoadTable table = read_table(input);
  std::vector<std::size_t> left_index, right_index;
  for (const auto& name : left_columns) left_index.push_back(column_index(table, name));
  for (const auto& name : right_columns) right_index.push_back(column_index(table, name));

  gait::GaitPhaseClassifierConfig config;
  config.cells_per_foot = left_columns.size();
  gait::GaitPhaseClassifier classifier(config);
  gait::FootPressures pressures;
  std::ostringstream output;
  output << "time,left_phase,right_phase\n";
  for (std::size_t row = 0; row < table.time_s.size(); ++row) {
    for (std::size_t c = 0; c < left_index.size(); ++c) {
      pressures.left[c] = table.columns[left_index[c]][row];
      pressures.right[c] = table.columns[right_index[c]][row];
    }
    const gait::GaitPhaseEstimate estimate = classifier.step(pressures, table.time_s[row]);
    output << table.time_text[row] << ',' << gait::to_string(estimate.left().phase) << ','
           << gait::to_string(estimate.right().phase) << '\n';
  }
  std::cout << output.str() << std::flush;
  return 0;
}

}  // namespace

int gait_classify_command(int argc, char** argv) {
  CLI::App app{
      "Classify recorded per-foot load or plantar pressure (any unit) into stance/swing per leg; "
      "prints time,left_phase,right_phase",
      "exo-sim gait-classify"};
  std::string input;
  std::vector<std::string> columns, left_columns, right_columns;
  app.add_option("--input", input, "CSV: first column time (s), then load/pressure columns")
      ->required();
  app.add_option("--column", columns,
                 "load column; its foot is read from the name (contains left/right or starts "
                 "with l_/r_); repeat for several cells per foot")
      ->take_all();
  app.add_option("--left-column", left_columns, "load column of the left foot (repeatable)")
      ->take_all();
  app.add_option("--right-column", right_columns, "load column of the right foot (repeatable)")
      ->take_all();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& help) {
    return app.exit(help);
  } catch (const CLI::ParseError& error) {
    std::cerr << "exo-sim gait-classify: " << error.what() << " (see --help)\n";
    return 2;
  }
  try {
    return run(input, columns, left_columns, right_columns);
  } catch (const std::exception& error) {
    std::cerr << "exo-sim gait-classify: " << error.what() << '\n';
    return 2;
  }
}

}  // namespace exo::sim
