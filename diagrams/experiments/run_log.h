#pragma once
/// RunLog — the table an example writes as DIR/<name>.csv: named columns of doubles, one row
/// per logged instant. The experiments' required columns, in this order, are
///
///   t, level_set, clearance, ee_x, ee_y, ee_z, ee_x_des, user_force, engaged, tau_1 … tau_n
///
/// (RunLogColumns(n)); examples may append more (level_set_true, q_1 … q_n, …).
///
///   t           s    simulated time of the row
///   level_set   1    f(x_tool, t) of the field the controller sees (eq. 2)
///   clearance   m    distance from the tool point to the nearest point of the TRUE surface
///   ee_x/y/z    m    tool (end-effector) point, world frame
///   ee_x_des    m    the commanded x of the tool (planar runs) or the operator's hand x (LWR)
///   user_force  N    ‖force of the operator's hand on the tool‖ (0 without a hand)
///   engaged     0/1  the constraint task is on (constrained mode)
///   tau_i       N m  joint torque commanded to the robot (after the zero-order hold)
///
/// CSV: a header row, then one row per sample, numbers in shortest round-trip form; NaN as "nan".
/// ReadCsv reads such a file back (for the tests and for the plots' own reading).
/// Errors: WriteCsv throws std::runtime_error naming the path if it cannot be written; ReadCsv
/// throws std::runtime_error naming the path and line for a missing file, a row of the wrong
/// width or a cell that is not a number; Column() throws std::out_of_range naming the column
/// and the columns that exist.

#include <filesystem>
#include <string>
#include <vector>

namespace dac::experiments {

std::vector<std::string> RunLogColumns(int num_joints);

class RunLog {
 public:
  RunLog() = default;
  explicit RunLog(std::vector<std::string> names);

  const std::vector<std::string>& names() const { return names_; }
  int num_columns() const { return static_cast<int>(names_.size()); }
  int num_rows() const {
    return num_columns() == 0 ? 0 : static_cast<int>(data_.size()) / num_columns();
  }
  bool HasColumn(const std::string& name) const;
  int ColumnIndex(const std::string& name) const;
  /// A copy of one column.
  std::vector<double> Column(const std::string& name) const;
  double At(int row, int column) const {
    return data_[static_cast<std::size_t>(row * num_columns() + column)];
  }
  /// Every value, row by row (num_rows() × num_columns(), row-major).
  const std::vector<double>& values() const { return data_; }

  /// Appends a row (size num_columns(); else std::invalid_argument).
  void Append(const std::vector<double>& row);
  void Append(const double* row, int size);
  void Reserve(int rows);
  void Clear() { data_.clear(); }

  void WriteCsv(const std::filesystem::path& path) const;
  static RunLog ReadCsv(const std::filesystem::path& path);

 private:
  std::vector<std::string> names_;
  std::vector<double> data_;
};

}  // namespace dac::experiments
