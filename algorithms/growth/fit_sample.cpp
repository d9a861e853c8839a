#include "algorithms/growth/fit_sample.hpp"

namespace asbuilt {

void FitSample::Add(std::uint64_t member, const Vec3& p, const Vec3& n) {
  if (member % stride) return;
  points.push_back(p);
  normals.push_back(n);
  members.push_back(member);
  if (points.size() < cap) return;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    if ((members[i] / stride) % 2 == 0) {
      points[kept] = points[i];
      normals[kept] = normals[i];
      members[kept++] = members[i];
    }
  points.resize(kept);
  normals.resize(kept);
  members.resize(kept);
  stride *= 2;
}

void FitSample::Truncate(std::uint64_t size) {
  std::size_t keep = members.size();
  while (keep > 0 && members[keep - 1] >= size)
    --keep;
  points.resize(keep);
  normals.resize(keep);
  members.resize(keep);
}

}  // namespace asbuilt
