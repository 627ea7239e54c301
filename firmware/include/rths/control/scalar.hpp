#pragma once
// What the controller needs of its scalar type beyond Eigen: conversion to double at the I/O
// boundary and a health check. Floating point: finite. Fixed point (rths::fixed::Q): not
// pinned at either saturation bound.

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

namespace rths::control {

template <typename S>
double as_double(const S& x) {
  if constexpr (std::is_floating_point_v<S>) return static_cast<double>(x);
  else return x.to_double();
}

template <typename S>
bool healthy(const S& x) {
  if constexpr (std::is_floating_point_v<S>) return std::isfinite(x);
  else return x != Eigen::NumTraits<S>::highest() && x != Eigen::NumTraits<S>::lowest();
}

template <typename Derived>
bool all_healthy(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    if (!healthy(m.derived().coeff(i))) return false;
  return true;
}

}  // namespace rths::control
