#pragma once
/// Reading and writing PointClouds (paper §III.A: surface points from a file of points, or the
/// vertices of a CT-registered mesh).
///
///   LoadXyz            ASCII, one point per line "x y z [anything else]" (spaces, tabs or
///                      commas); blank lines and lines starting with '#' are skipped
///   ParseXyz           the same from text in memory (e.g. a file embedded in the library),
///                      `file` naming it in errors
///   LoadPly            PLY ascii / binary_little_endian / binary_big_endian: element "vertex"
///                      with float or double properties x, y, z; every other property and element
///                      (faces, colours, normals, lists) is parsed and skipped
///   LoadMeshVertices   the vertices of an STL / OBJ / PLY (or any assimp-readable) mesh, through
///                      assimp (node transforms applied), each distinct position kept once, in
///                      order of first appearance (an STL lists a corner once per facet)
///   LoadPointCloud     picks one of the above by extension (.xyz .txt .csv | .ply | .stl .obj ...)
///   SaveXyz, SavePly   positions only, full double precision (for round trips); velocities,
///                      accelerations and the timestamp are not written (the frame goes into a
///                      PLY comment)
///
/// A float property read from an ASCII PLY is rounded to float, as it would be in a binary file.
///
/// A malformed, truncated or unreadable file throws PointCloudFileError, whose message names the
/// file, the line (text) or byte offset (binary), and what is wrong, e.g.
///   "scan.ply: byte 1234: truncated: vertex 57 of 100 needs 24 bytes, 5 remain".
/// Non-finite coordinates follow the NonFinitePolicy: kReject throws PointCloudFileError at the
/// point's line/byte; kDropAndCount drops them (PointCloud::dropped_count()).

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "dac/systems/constraints/point_cloud.h"

namespace dac::constraints {

class PointCloudFileError : public std::runtime_error {
 public:
  /// location: "line 12", "byte 345" or "" (whole file); the message is
  /// "<file>: <location>: <what>".
  PointCloudFileError(const std::filesystem::path& file, const std::string& location,
                      const std::string& what);
  const std::filesystem::path& file() const { return file_; }
  const std::string& location() const { return location_; }

 private:
  std::filesystem::path file_;
  std::string location_;
};

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

PointCloud LoadXyz(const std::filesystem::path& file,
                   NonFinitePolicy policy = NonFinitePolicy::kReject);
PointCloud ParseXyz(std::string_view text, const std::filesystem::path& file,
                    NonFinitePolicy policy = NonFinitePolicy::kReject);
PointCloud LoadPly(const std::filesystem::path& file,
                   NonFinitePolicy policy = NonFinitePolicy::kReject);
PointCloud LoadMeshVertices(const std::filesystem::path& file,
                            NonFinitePolicy policy = NonFinitePolicy::kReject);
/// By extension (case-insensitive): .xyz .txt .csv → LoadXyz, .ply → LoadPly, .stl .obj .off
/// .dae .fbx .3ds → LoadMeshVertices; anything else throws PointCloudFileError.
PointCloud LoadPointCloud(const std::filesystem::path& file,
                          NonFinitePolicy policy = NonFinitePolicy::kReject);

void SaveXyz(const PointCloud& cloud, const std::filesystem::path& file);
void SavePly(const PointCloud& cloud, const std::filesystem::path& file,
             PlyEncoding encoding = PlyEncoding::kBinaryLittleEndian);

}  // namespace dac::constraints
