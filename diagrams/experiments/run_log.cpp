#include "dac/diagrams/experiments/run_log.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace dac::experiments {

std::vector<std::string> RunLogColumns(int num_joints) {
  std::vector<std::string> names = {"t",    "level_set", "clearance",  "ee_x",   "ee_y",
                                    "ee_z", "ee_x_des",  "user_force", "engaged"};
  for (int i = 1; i <= num_joints; ++i) names.push_back("tau_" + std::to_string(i));
  return names;
}

RunLog::RunLog(std::vector<std::string> names) : names_(std::move(names)) {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (names_[i] == names_[j]) {
        throw std::invalid_argument("RunLog: duplicate column '" + names_[i] + "'");
      }
    }
    if (names_[i].empty() || names_[i].find_first_of(",\"\n\r") != std::string::npos) {
      throw std::invalid_argument("RunLog: bad column name '" + names_[i] + "'");
    }
  }
}

bool RunLog::HasColumn(const std::string& name) const {
  for (const auto& n : names_) {
    if (n == name) return true;
  }
  return false;
}

int RunLog::ColumnIndex(const std::string& name) const {
  for (int i = 0; i < num_columns(); ++i) {
    if (names_[static_cast<std::size_t>(i)] == name) return i;
  }
  std::string all;
  for (const auto& n : names_) all += (all.empty() ? "" : ", ") + n;
  throw std::out_of_range("RunLog: no column '" + name + "' (columns: " + all + ")");
}

std::vector<double> RunLog::Column(const std::string& name) const {
  const int c = ColumnIndex(name);
  std::vector<double> out(static_cast<std::size_t>(num_rows()));
  for (int r = 0; r < num_rows(); ++r) out[static_cast<std::size_t>(r)] = At(r, c);
  return out;
}

void RunLog::Append(const std::vector<double>& row) {
  Append(row.data(), static_cast<int>(row.size()));
}

void RunLog::Append(const double* row, int size) {
  if (size != num_columns()) {
    throw std::invalid_argument("RunLog::Append: row has " + std::to_string(size) +
                                " values, the log has " + std::to_string(num_columns()) +
                                " columns");
  }
  data_.insert(data_.end(), row, row + size);
}

void RunLog::Reserve(int rows) {
  data_.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(num_columns()));
}

void RunLog::WriteCsv(const std::filesystem::path& path) const {
  struct Closer {
    void operator()(std::FILE* f) const {
      if (f != nullptr) std::fclose(f);
    }
  };
  std::unique_ptr<std::FILE, Closer> file(std::fopen(path.c_str(), "w"));
  if (!file) {
    throw std::runtime_error("RunLog::WriteCsv: cannot write '" + path.string() +
                             "': " + std::strerror(errno));
  }
  std::string line;
  for (int c = 0; c < num_columns(); ++c) {
    line += (c == 0 ? "" : ",") + names_[static_cast<std::size_t>(c)];
  }
  line += '\n';
  std::fputs(line.c_str(), file.get());
  char buffer[64];
  for (int r = 0; r < num_rows(); ++r) {
    line.clear();
    for (int c = 0; c < num_columns(); ++c) {
      if (c > 0) line += ',';
      const double x = At(r, c);
      if (std::isnan(x)) {
        line += "nan";
      } else {
        const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
        line.append(buffer, result.ptr);
      }
    }
    line += '\n';
    std::fputs(line.c_str(), file.get());
  }
  if (std::fflush(file.get()) != 0) {
    throw std::runtime_error("RunLog::WriteCsv: writing '" + path.string() +
                             "' failed: " + std::strerror(errno));
  }
}

RunLog RunLog::ReadCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("RunLog::ReadCsv: cannot open '" + path.string() + "'");
  std::string line;
  if (!std::getline(in, line)) {
    throw std::runtime_error("RunLog::ReadCsv: '" + path.string() + "' is empty");
  }
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) names.push_back(cell);
  }
  RunLog log(names);
  std::vector<double> row;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    row.clear();
    std::size_t start = 0;
    while (start <= line.size()) {
      std::size_t end = line.find(',', start);
      if (end == std::string::npos) end = line.size();
      const std::string cell = line.substr(start, end - start);
      double x = 0.0;
      if (cell == "nan" || cell == "NaN") {
        x = std::nan("");
      } else {
        const auto result = std::from_chars(cell.data(), cell.data() + cell.size(), x);
        if (result.ec != std::errc() || result.ptr != cell.data() + cell.size()) {
          throw std::runtime_error("RunLog::ReadCsv: " + path.string() + ":" +
                                   std::to_string(line_number) + ": '" + cell +
                                   "' is not a number");
        }
      }
      row.push_back(x);
      start = end + 1;
    }
    if (static_cast<int>(row.size()) != log.num_columns()) {
      throw std::runtime_error("RunLog::ReadCsv: " + path.string() + ":" +
                               std::to_string(line_number) + ": " + std::to_string(row.size()) +
                               " cells, the header has " + std::to_string(log.num_columns()));
    }
    log.Append(row);
  }
  return log;
}

}  // namespace dac::experiments
