#include "dac/systems/primitives/vector_logger.h"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "dac/systems/primitives/argument_checks.h"

namespace dac::systems {

namespace {
const char* const kBlock = "VectorLogger";

int CheckedSize(int size) {
  internal::CheckPositiveSize(kBlock, "size", size);
  return size;
}

double CheckedPeriod(double period, double offset) {
  internal::CheckPeriod(kBlock, "publish_period", period);
  internal::CheckOffset(kBlock, "offset", offset);
  return period;
}

struct FileCloser {
  void operator()(std::FILE* file) const {
    if (file != nullptr) std::fclose(file);
  }
};
}  // namespace

void VectorLogger::Log::Append(double time, const Eigen::Ref<const Eigen::VectorXd>& value) {
  times_.push_back(time);
  data_.insert(data_.end(), value.data(), value.data() + value.size());
}

void VectorLogger::Log::Clear() {
  times_.clear();
  data_.clear();
}

void VectorLogger::Log::Reserve(int num_samples) {
  times_.reserve(static_cast<size_t>(num_samples));
  data_.reserve(static_cast<size_t>(num_samples) * static_cast<size_t>(size_));
}

VectorLogger::VectorLogger(int size, double publish_period, double offset)
    : size_(CheckedSize(size)),
      period_(CheckedPeriod(publish_period, offset)),
      u_(DeclareVectorInputPort("u", size_)) {
  scratch_index_ = DeclareScratch(Log(size_));
  DeclarePeriodicPublishEvent(publish_period, offset,
                              [this](const Context& context) { Record(context); });
}

VectorLogger::VectorLogger(int size)
    : size_(CheckedSize(size)), u_(DeclareVectorInputPort("u", size_)) {
  scratch_index_ = DeclareScratch(Log(size_));
  DeclarePerStepPublishEvent([this](const Context& context) { Record(context); });
}

void VectorLogger::Record(const Context& context) const {
  MutableLog(context).Append(context.get_time(), EvalVectorInput(context, u_));
}

VectorLogger::Log& VectorLogger::MutableLog(const Context& context) const {
  return GetMyContextFromRoot(context).get_mutable_scratch<Log>(scratch_index_);
}

const VectorLogger::Log& VectorLogger::GetLog(const Context& context) const {
  return MutableLog(context);
}

void VectorLogger::ClearLog(const Context& context) const { MutableLog(context).Clear(); }

VectorLogger::Log VectorLogger::TakeLog(const Context& context) const {
  Log& log = MutableLog(context);
  Log taken = std::move(log);
  log = Log(size_);
  return taken;
}

void VectorLogger::ReserveLog(const Context& context, int num_samples) const {
  MutableLog(context).Reserve(num_samples);
}

void VectorLogger::WriteCsv(const Context& context, const std::string& path) const {
  std::vector<std::string> names;
  for (int i = 0; i < size_; ++i) names.push_back("u" + std::to_string(i));
  WriteCsv(context, path, names);
}

void VectorLogger::WriteCsv(const Context& context, const std::string& path,
                            const std::vector<std::string>& column_names) const {
  if (static_cast<int>(column_names.size()) != size_) {
    internal::ThrowArgument("VectorLogger::WriteCsv", "column_names",
                            "has " + std::to_string(column_names.size()) +
                                " names, but the logged vector has size " + std::to_string(size_) +
                                " (the time column is added)");
  }
  for (size_t i = 0; i < column_names.size(); ++i) {
    if (column_names[i].find_first_of(",\"\r\n") != std::string::npos) {
      internal::ThrowArgument("VectorLogger::WriteCsv", "column_names",
                              "entry " + std::to_string(i) + " ('" + column_names[i] +
                                  "') contains a comma, quote or line break");
    }
  }
  const Log& log = GetLog(context);
  errno = 0;
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "w"));
  if (!file) {
    throw std::runtime_error("VectorLogger::WriteCsv: cannot open '" + path +
                             "' for writing: " + std::strerror(errno));
  }
  std::string line = "time";
  for (const std::string& name : column_names) line += "," + name;
  line += "\n";
  bool ok = std::fputs(line.c_str(), file.get()) >= 0;
  const auto times = log.sample_times();
  const auto data = log.data();
  char buffer[32];
  for (int k = 0; ok && k < log.num_samples(); ++k) {
    line.clear();
    for (int column = -1; column < size_; ++column) {
      const double v = column < 0 ? times[k] : data(column, k);
      const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
      if (column >= 0) line += ',';
      line.append(buffer, result.ptr);
    }
    line += '\n';
    ok = std::fputs(line.c_str(), file.get()) >= 0;
  }
  std::FILE* raw = file.release();
  if (std::fclose(raw) != 0) ok = false;
  if (!ok) {
    throw std::runtime_error("VectorLogger::WriteCsv: writing '" + path +
                             "' failed: " + std::strerror(errno));
  }
}

}  // namespace dac::systems
