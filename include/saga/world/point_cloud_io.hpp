#pragma once
// Point-cloud files as ROS tools write them: PCD (ascii, binary, binary_compressed) and PLY
// (ascii, binary little/big endian). Only x, y, z are kept. Malformed or truncated files throw
// saga::Error naming the file and the problem.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace saga::world {

using PointCloud = std::vector<Eigen::Vector3f>;

PointCloud read_pcd(const std::string& path);
PointCloud read_ply(const std::string& path);
PointCloud read_point_cloud(const std::string& path);  // by extension

enum class PcdEncoding { kAscii, kBinary };
enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
void write_pcd(const PointCloud& cloud, const std::string& path, PcdEncoding encoding);
void write_ply(const PointCloud& cloud, const std::string& path, PlyEncoding encoding);

}  // namespace saga::world
