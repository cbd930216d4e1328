/// @file
/// @brief Eigen types shared by all geometry: row-major point sets and index sets.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace gears {

/// #N by 3 row-major points (vertices, samples, joints), metres.
using Points = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #N by 3 row-major double points, for accumulation-sensitive code.
using PointsD = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// #F by 3 row-major triangle indices.
using Faces = Eigen::Matrix<int32_t, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Row-major dynamic float matrix.
using MatrixXfR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

using Vec3 = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3f;
using Mat3d = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4f;

}  // namespace gears
