#include "dac/systems/constraints/point_cloud_io.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string_view>
#include <unordered_set>
#include <utility>
#include <vector>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace dac::constraints {

PointCloudFileError::PointCloudFileError(const std::filesystem::path& file,
                                         const std::string& location, const std::string& what)
    : std::runtime_error(file.string() + ": " + (location.empty() ? "" : location + ": ") + what),
      file_(file),
      location_(location) {}

namespace {

std::string Line(std::size_t n) { return "line " + std::to_string(n); }
std::string Byte(std::size_t n) { return "byte " + std::to_string(n); }

std::string ReadWholeFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw PointCloudFileError(file, "", "cannot open the file for reading");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw PointCloudFileError(file, "", "read error");
  return data;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Splits a line into tokens separated by whitespace (and commas when `commas`).
void Tokenize(std::string_view line, bool commas, std::vector<std::string_view>* out) {
  out->clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (IsSpace(line[i]) || (commas && line[i] == ','))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !(IsSpace(line[i]) || (commas && line[i] == ','))) ++i;
    if (i > start) out->push_back(line.substr(start, i - start));
  }
}

// Parses a whole token as a double (accepts a leading '+', "inf", "nan").
std::optional<double> ParseDouble(std::string_view t) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || t.empty()) return std::nullopt;
  return v;
}

std::optional<long long> ParseInteger(std::string_view t) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size() || t.empty()) return std::nullopt;
  return v;
}

std::string FormatPoint(const std::array<double, 3>& p) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

// Collects points, applying the non-finite policy with the point's location.
class PointCollector {
 public:
  PointCollector(const std::filesystem::path& file, NonFinitePolicy policy)
      : file_(file), policy_(policy) {}
  void Reserve(std::size_t n) { xyz_.reserve(3 * n); }
  void Add(const std::array<double, 3>& p, const std::string& location) {
    if (policy_ == NonFinitePolicy::kReject &&
        !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) {
      throw PointCloudFileError(
          file_, location, "non-finite point " + FormatPoint(p) + " (NonFinitePolicy::kReject)");
    }
    xyz_.insert(xyz_.end(), p.begin(), p.end());
  }
  // Under kDropAndCount the non-finite points are still here; PointCloud drops and counts them.
  PointCloud Finish() {
    Eigen::Matrix3Xd m = Eigen::Map<const Eigen::Matrix3Xd>(
        xyz_.data(), 3, static_cast<Eigen::Index>(xyz_.size() / 3));
    return PointCloud(std::move(m), policy_);
  }

 private:
  const std::filesystem::path& file_;
  NonFinitePolicy policy_;
  std::vector<double> xyz_;
};

// Iterates over the lines of a text buffer, counting them from 1.
class LineReader {
 public:
  LineReader(std::string_view data, std::size_t pos = 0, std::size_t line = 0)
      : data_(data), pos_(pos), line_(line) {}
  bool Next(std::string_view* out) {
    if (pos_ >= data_.size()) return false;
    const std::size_t end = data_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? data_.size() : end;
    std::string_view l = data_.substr(pos_, stop - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos_ = end == std::string_view::npos ? data_.size() : end + 1;
    ++line_;
    *out = l;
    return true;
  }
  std::size_t line() const { return line_; }
  std::size_t pos() const { return pos_; }

 private:
  std::string_view data_;
  std::size_t pos_;
  std::size_t line_;
};

// ---------------------------------------------------------------- PLY

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ParsePlyType(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::kInt8;
  if (t == "uchar" || t == "uint8") return PlyType::kUint8;
  if (t == "short" || t == "int16") return PlyType::kInt16;
  if (t == "ushort" || t == "uint16") return PlyType::kUint16;
  if (t == "int" || t == "int32") return PlyType::kInt32;
  if (t == "uint" || t == "uint32") return PlyType::kUint32;
  if (t == "float" || t == "float32") return PlyType::kFloat32;
  if (t == "double" || t == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

std::size_t PlyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsIntegral(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t header_line = 0;
};

enum class PlyFormat { kAscii, kBinaryLittle, kBinaryBig };

// Reads one binary scalar of type t at data[pos] as a double.
double ReadBinary(const char* p, PlyType t, bool swap) {
  unsigned char b[8];
  const std::size_t n = PlyTypeSize(t);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case PlyType::kInt8: {
      std::int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case PlyType::kUint8:
      return b[0];
    case PlyType::kInt16: {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::kInt32: {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0.0;
}

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;  // byte offset of the first body byte
  std::size_t body_line = 0;    // number of header lines
};

// The format of a 'format' line (tokens tok), at `where`.
PlyFormat ParsePlyFormat(const std::filesystem::path& file, const std::string& where,
                         const std::vector<std::string_view>& tok) {
  if (tok.size() != 3 || tok[2] != "1.0") {
    throw PointCloudFileError(file, where,
                              "bad header: expected 'format <ascii|binary_little_endian|"
                              "binary_big_endian> 1.0'");
  }
  if (tok[1] == "ascii") return PlyFormat::kAscii;
  if (tok[1] == "binary_little_endian") return PlyFormat::kBinaryLittle;
  if (tok[1] == "binary_big_endian") return PlyFormat::kBinaryBig;
  throw PointCloudFileError(file, where,
                            "bad header: unknown format '" + std::string(tok[1]) + "'");
}

// The element of an 'element' line (tokens tok), header line `line`.
PlyElement ParsePlyElement(const std::filesystem::path& file, std::size_t line,
                           const std::vector<std::string_view>& tok) {
  const std::string where = Line(line);
  if (tok.size() != 3) {
    throw PointCloudFileError(file, where, "bad header: expected 'element <name> <count>'");
  }
  const auto count = ParseInteger(tok[2]);
  if (!count || *count < 0) {
    throw PointCloudFileError(
        file, where,
        "bad header: element count '" + std::string(tok[2]) + "' is not a non-negative integer");
  }
  PlyElement e;
  e.name = std::string(tok[1]);
  e.count = static_cast<std::size_t>(*count);
  e.header_line = line;
  return e;
}

// The property of a 'property' line (tokens tok): a scalar or a list, at `where`.
PlyProperty ParsePlyProperty(const std::filesystem::path& file, const std::string& where,
                             const std::vector<std::string_view>& tok) {
  PlyProperty p;
  if (tok.size() == 5 && tok[1] == "list") {
    const auto ct = ParsePlyType(tok[2]);
    const auto it = ParsePlyType(tok[3]);
    if (!ct || !it || !IsIntegral(*ct)) {
      throw PointCloudFileError(
          file, where,
          "bad header: bad list types '" + std::string(tok[2]) + " " + std::string(tok[3]) + "'");
    }
    p.is_list = true;
    p.count_type = *ct;
    p.type = *it;
    p.name = std::string(tok[4]);
  } else if (tok.size() == 3) {
    const auto t = ParsePlyType(tok[1]);
    if (!t) {
      throw PointCloudFileError(file, where,
                                "bad header: unknown property type '" + std::string(tok[1]) + "'");
    }
    p.type = *t;
    p.name = std::string(tok[2]);
  } else {
    throw PointCloudFileError(
        file, where,
        "bad header: expected 'property <type> <name>' or 'property list <count type> "
        "<item type> <name>'");
  }
  return p;
}

PlyHeader ParsePlyHeader(const std::filesystem::path& file, std::string_view data) {
  PlyHeader h;
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  if (!lines.Next(&line) || line != "ply") {
    throw PointCloudFileError(file, Line(1), "bad header: the first line must be 'ply'");
  }
  bool have_format = false;
  bool ended = false;
  while (lines.Next(&line)) {
    const std::string where = Line(lines.line());
    Tokenize(line, false, &tok);
    if (tok.empty()) throw PointCloudFileError(file, where, "bad header: empty header line");
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      h.format = ParsePlyFormat(file, where, tok);
      have_format = true;
    } else if (key == "element") {
      h.elements.push_back(ParsePlyElement(file, lines.line(), tok));
    } else if (key == "property") {
      if (h.elements.empty()) {
        throw PointCloudFileError(file, where, "bad header: 'property' before any 'element'");
      }
      h.elements.back().properties.push_back(ParsePlyProperty(file, where, tok));
    } else {
      throw PointCloudFileError(file, where,
                                "bad header: unknown keyword '" + std::string(key) + "'");
    }
  }
  if (!ended) {
    throw PointCloudFileError(file, Line(lines.line()),
                              "bad header: the file ends before 'end_header'");
  }
  if (!have_format) throw PointCloudFileError(file, Line(2), "bad header: no 'format' line");
  h.body_offset = lines.pos();
  h.body_line = lines.line();
  return h;
}

// Indices of x, y, z in the vertex element, checked to be float/double scalars.
std::array<std::size_t, 3> VertexXyz(const std::filesystem::path& file, const PlyElement& v) {
  std::array<std::size_t, 3> idx{};
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const auto it = std::find_if(v.properties.begin(), v.properties.end(),
                                 [&](const PlyProperty& p) { return p.name == names[a]; });
    if (it == v.properties.end()) {
      throw PointCloudFileError(
          file, Line(v.header_line),
          std::string("bad header: element 'vertex' has no property '") + names[a] + "'");
    }
    if (it->is_list || IsIntegral(it->type)) {
      throw PointCloudFileError(file, Line(v.header_line),
                                std::string("bad header: vertex property '") + names[a] +
                                    "' must be a float or double scalar");
    }
    idx[static_cast<std::size_t>(a)] = static_cast<std::size_t>(it - v.properties.begin());
  }
  return idx;
}

void ReadPlyAscii(const std::filesystem::path& file, std::string_view data, const PlyHeader& h,
                  std::size_t vertex_element, const std::array<std::size_t, 3>& xyz,
                  PointCollector* out) {
  LineReader lines(data, h.body_offset, h.body_line);
  std::string_view line;
  std::vector<std::string_view> tok;
  std::array<double, 3> p{};
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    for (std::size_t k = 0; k < el.count; ++k) {
      // One element instance per (non-blank) line.
      do {
        if (!lines.Next(&line)) {
          throw PointCloudFileError(file, Line(lines.line()),
                                    "truncated: the file ends after " + std::to_string(k) + " of " +
                                        std::to_string(el.count) + " '" + el.name +
                                        "' elements declared in the header");
        }
        Tokenize(line, false, &tok);
      } while (tok.empty());
      const std::string where = Line(lines.line());
      std::size_t t = 0;
      for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
        const PlyProperty& prop = el.properties[pi];
        std::size_t n_items = 1;
        if (prop.is_list) {
          if (t >= tok.size()) {
            throw PointCloudFileError(file, where,
                                      "too few values for '" + el.name + "' " + std::to_string(k) +
                                          " (list '" + prop.name + "')");
          }
          const auto c = ParseInteger(tok[t]);
          if (!c || *c < 0) {
            throw PointCloudFileError(file, where,
                                      "non-numeric or negative list count '" + std::string(tok[t]) +
                                          "' for '" + prop.name + "'");
          }
          ++t;
          n_items = static_cast<std::size_t>(*c);
        }
        for (std::size_t item = 0; item < n_items; ++item, ++t) {
          if (t >= tok.size()) {
            throw PointCloudFileError(file, where,
                                      "too few values for '" + el.name + "' " + std::to_string(k) +
                                          ": expected a value for '" + prop.name + "' in column " +
                                          std::to_string(t + 1));
          }
          const bool numeric = IsIntegral(prop.type) ? ParseInteger(tok[t]).has_value()
                                                     : ParseDouble(tok[t]).has_value();
          if (!numeric) {
            throw PointCloudFileError(file, where,
                                      "non-numeric token '" + std::string(tok[t]) +
                                          "' for property '" + prop.name + "' in column " +
                                          std::to_string(t + 1));
          }
          if (e == vertex_element && !prop.is_list) {
            for (int a = 0; a < 3; ++a) {
              if (xyz[static_cast<std::size_t>(a)] == pi) {
                // A float property means float precision, as in a binary file.
                const double v = *ParseDouble(tok[t]);
                p[static_cast<std::size_t>(a)] =
                    prop.type == PlyType::kFloat32 ? static_cast<double>(static_cast<float>(v)) : v;
              }
            }
          }
        }
      }
      if (t != tok.size()) {
        throw PointCloudFileError(file, where,
                                  "too many values for '" + el.name + "' " + std::to_string(k) +
                                      ": " + std::to_string(tok.size()) + " tokens, expected " +
                                      std::to_string(t));
      }
      if (e == vertex_element) out->Add(p, where);
    }
  }
  while (lines.Next(&line)) {
    Tokenize(line, false, &tok);
    if (!tok.empty()) {
      throw PointCloudFileError(file, Line(lines.line()),
                                "unexpected data after the last element: the header declares " +
                                    std::to_string(h.elements[vertex_element].count) +
                                    " vertices (wrong vertex count?)");
    }
  }
}

void ReadPlyBinary(const std::filesystem::path& file, std::string_view data, const PlyHeader& h,
                   std::size_t vertex_element, const std::array<std::size_t, 3>& xyz,
                   PointCollector* out) {
  const bool file_little = h.format == PlyFormat::kBinaryLittle;
  const bool swap = file_little != (std::endian::native == std::endian::little);
  std::size_t pos = h.body_offset;
  auto need = [&](std::size_t bytes, const PlyElement& el, std::size_t k) {
    if (data.size() - pos < bytes) {
      throw PointCloudFileError(file, Byte(pos),
                                "truncated: '" + el.name + "' " + std::to_string(k) + " of " +
                                    std::to_string(el.count) + " needs " + std::to_string(bytes) +
                                    " bytes, " + std::to_string(data.size() - pos) + " remain");
    }
  };
  std::array<double, 3> p{};
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    const PlyElement& el = h.elements[e];
    // Fixed-size elements (no lists) are checked once per instance.
    bool fixed = true;
    std::size_t fixed_size = 0;
    for (const PlyProperty& prop : el.properties) {
      fixed = fixed && !prop.is_list;
      fixed_size += PlyTypeSize(prop.type);
    }
    for (std::size_t k = 0; k < el.count; ++k) {
      const std::size_t start = pos;
      if (fixed) need(fixed_size, el, k);
      for (std::size_t pi = 0; pi < el.properties.size(); ++pi) {
        const PlyProperty& prop = el.properties[pi];
        if (prop.is_list) {
          need(PlyTypeSize(prop.count_type), el, k);
          const double c = ReadBinary(data.data() + pos, prop.count_type, swap);
          pos += PlyTypeSize(prop.count_type);
          if (c < 0) {
            throw PointCloudFileError(file, Byte(pos - PlyTypeSize(prop.count_type)),
                                      "negative list count for '" + prop.name + "'");
          }
          const auto bytes = static_cast<std::size_t>(c) * PlyTypeSize(prop.type);
          need(bytes, el, k);
          pos += bytes;
          continue;
        }
        if (!fixed) need(PlyTypeSize(prop.type), el, k);
        if (e == vertex_element) {
          for (int a = 0; a < 3; ++a) {
            if (xyz[static_cast<std::size_t>(a)] == pi) {
              p[static_cast<std::size_t>(a)] = ReadBinary(data.data() + pos, prop.type, swap);
            }
          }
        }
        pos += PlyTypeSize(prop.type);
      }
      if (e == vertex_element) out->Add(p, Byte(start));
    }
  }
  if (pos != data.size()) {
    throw PointCloudFileError(file, Byte(pos),
                              std::to_string(data.size() - pos) +
                                  " bytes of unexpected data after the last element: the header "
                                  "declares " +
                                  std::to_string(h.elements[vertex_element].count) +
                                  " vertices (wrong vertex count?)");
  }
}

struct FloatTripleHash {
  std::size_t operator()(const std::array<float, 3>& p) const {
    std::size_t h = 0;
    for (float f : p) {
      f += 0.0f;  // −0 and +0 compare equal, so they must hash alike
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      h = h * 0x9E3779B97F4A7C15ull + bits;
    }
    return h;
  }
};

std::string LowerExtension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::ofstream OpenForWriting(const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw PointCloudFileError(file, "", "cannot open the file for writing");
  return out;
}

void FinishWriting(std::ofstream& out, const std::filesystem::path& file) {
  out.flush();
  if (!out) throw PointCloudFileError(file, "", "write error");
}

}  // namespace

PointCloud LoadXyz(const std::filesystem::path& file, NonFinitePolicy policy) {
  return ParseXyz(ReadWholeFile(file), file, policy);
}

PointCloud ParseXyz(std::string_view data, const std::filesystem::path& file,
                    NonFinitePolicy policy) {
  PointCollector out(file, policy);
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  while (lines.Next(&line)) {
    Tokenize(line, true, &tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string where = Line(lines.line());
    if (tok.size() < 3) {
      throw PointCloudFileError(
          file, where,
          "expected 3 coordinates 'x y z', found " + std::to_string(tok.size()) + " token(s)");
    }
    std::array<double, 3> p{};
    for (std::size_t a = 0; a < 3; ++a) {
      const auto v = ParseDouble(tok[a]);
      if (!v) {
        throw PointCloudFileError(
            file, where,
            "non-numeric token '" + std::string(tok[a]) + "' in column " + std::to_string(a + 1));
      }
      p[a] = *v;
    }
    out.Add(p, where);
  }
  return out.Finish();
}

PointCloud LoadPly(const std::filesystem::path& file, NonFinitePolicy policy) {
  const std::string data = ReadWholeFile(file);
  const PlyHeader h = ParsePlyHeader(file, data);
  const auto vit = std::find_if(h.elements.begin(), h.elements.end(),
                                [](const PlyElement& e) { return e.name == "vertex"; });
  if (vit == h.elements.end()) {
    throw PointCloudFileError(file, Line(h.body_line), "bad header: no element 'vertex'");
  }
  const auto vertex_element = static_cast<std::size_t>(vit - h.elements.begin());
  const std::array<std::size_t, 3> xyz = VertexXyz(file, *vit);
  PointCollector out(file, policy);
  // Reserve no more than the file could hold (a lying header must not cause a huge allocation).
  out.Reserve(std::min(vit->count, data.size() / 3));
  if (h.format == PlyFormat::kAscii) {
    ReadPlyAscii(file, data, h, vertex_element, xyz, &out);
  } else {
    ReadPlyBinary(file, data, h, vertex_element, xyz, &out);
  }
  return out.Finish();
}

PointCloud LoadMeshVertices(const std::filesystem::path& file, NonFinitePolicy policy) {
  if (!std::filesystem::is_regular_file(file)) {
    throw PointCloudFileError(file, "", "cannot open the file for reading (not a regular file)");
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file.string(), aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (scene == nullptr) {
    throw PointCloudFileError(
        file, "", std::string("assimp cannot read the mesh: ") + importer.GetErrorString());
  }
  if (scene->mNumMeshes == 0) {
    throw PointCloudFileError(file, "", "the file holds no mesh");
  }
  // assimp keeps one vertex per (position, normal, ...) combination, so an STL's corners appear
  // once per facet: keep each distinct position once, in order of first appearance.
  PointCollector out(file, policy);
  std::unordered_set<std::array<float, 3>, FloatTripleHash> seen;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!seen.insert({p.x, p.y, p.z}).second) continue;
      out.Add({p.x, p.y, p.z}, "mesh " + std::to_string(m) + " vertex " + std::to_string(v));
    }
  }
  return out.Finish();
}

PointCloud LoadPointCloud(const std::filesystem::path& file, NonFinitePolicy policy) {
  const std::string ext = LowerExtension(file);
  if (ext == ".xyz" || ext == ".txt" || ext == ".csv") return LoadXyz(file, policy);
  if (ext == ".ply") return LoadPly(file, policy);
  if (ext == ".stl" || ext == ".obj" || ext == ".off" || ext == ".dae" || ext == ".fbx" ||
      ext == ".3ds") {
    return LoadMeshVertices(file, policy);
  }
  throw PointCloudFileError(file, "",
                            "unknown extension '" + ext +
                                "' (expected .xyz .txt .csv .ply .stl .obj .off .dae .fbx .3ds)");
}

void SaveXyz(const PointCloud& cloud, const std::filesystem::path& file) {
  std::ofstream out = OpenForWriting(file);
  char buf[128];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto p = cloud.position(i);
    const int n = std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    out.write(buf, n);
  }
  FinishWriting(out, file);
}

void SavePly(const PointCloud& cloud, const std::filesystem::path& file, PlyEncoding encoding) {
  std::ofstream out = OpenForWriting(file);
  const char* format = encoding == PlyEncoding::kAscii                ? "ascii"
                       : encoding == PlyEncoding::kBinaryLittleEndian ? "binary_little_endian"
                                                                      : "binary_big_endian";
  out << "ply\nformat " << format << " 1.0\ncomment written by dac::constraints::SavePly\n";
  if (!cloud.frame().empty()) out << "comment frame " << cloud.frame() << "\n";
  out << "element vertex " << cloud.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  if (encoding == PlyEncoding::kAscii) {
    char buf[128];
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto p = cloud.position(i);
      const int n = std::snprintf(buf, sizeof(buf), "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
      out.write(buf, n);
    }
  } else {
    const bool swap = (encoding == PlyEncoding::kBinaryLittleEndian) !=
                      (std::endian::native == std::endian::little);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      for (int a = 0; a < 3; ++a) {
        char b[8];
        const double v = cloud.position(i)[a];
        std::memcpy(b, &v, 8);
        if (swap) std::reverse(b, b + 8);
        out.write(b, 8);
      }
    }
  }
  FinishWriting(out, file);
}

}  // namespace dac::constraints
