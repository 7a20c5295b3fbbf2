// The hashes of mkp/collision/environment_model.hpp: hashBytes and StreamHash (cache keys and
// payload checks, of the collision model and of the mesh cache), and GeometryHasher (a model's
// key fed an obstacle at a time).
#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>

#include "mkp/collision/environment_model.hpp"

namespace mkp::collision {

namespace {
// Two independent lanes of a multiply-xorshift over 8-byte words (about 4 GB/s here), folded
// with the tail and the length: enough to tell two meshes or a damaged file apart.
constexpr std::uint64_t kMul = 0x9e3779b97f4a7c15ULL;
inline void hashBlock(std::uint64_t& a, std::uint64_t& b, const unsigned char* p) {
  std::uint64_t w0, w1;
  std::memcpy(&w0, p, 8);
  std::memcpy(&w1, p + 8, 8);
  a = (a ^ w0) * kMul;
  a ^= a >> 29;
  b = (b ^ w1) * kMul;
  b ^= b >> 31;
}
}  // namespace

StreamHash::StreamHash(std::uint64_t seed) : a_(seed), b_(seed ^ 0xc2b2ae3d27d4eb4fULL) {}

void StreamHash::update(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  total_ += size;
  if (held_ > 0) {
    const std::size_t n = std::min(size, sizeof(carry_) - held_);
    std::memcpy(carry_ + held_, p, n);
    held_ += n;
    p += n;
    size -= n;
    if (held_ < sizeof(carry_)) return;
    hashBlock(a_, b_, carry_);
    held_ = 0;
  }
  std::size_t i = 0;
  for (; i + 16 <= size; i += 16) hashBlock(a_, b_, p + i);
  if (size > i) std::memcpy(carry_, p + i, size - i);
  held_ = size - i;
}

std::uint64_t StreamHash::finish() const {
  std::uint64_t a = a_, b = b_;
  std::size_t i = 0;
  if (held_ >= 8) {
    std::uint64_t w;
    std::memcpy(&w, carry_, 8);
    b = (b ^ w) * kMul;
    b ^= b >> 31;
    i = 8;
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, carry_ + i, held_ - i);
  a = (a ^ tail ^ (total_ << 1)) * kMul;
  a ^= (b * 0xff51afd7ed558ccdULL) ^ (a >> 33);
  a *= 0xc4ceb9fe1a85ec53ULL;
  return a ^ (a >> 32);
}

std::uint64_t hashBytes(const void* data, std::size_t size, std::uint64_t seed) {
  StreamHash h(seed);
  h.update(data, size);
  return h.finish();
}

void GeometryHasher::enter(Phase phase) {
  if (phase < phase_) throw std::logic_error("GeometryHasher: phases out of order");
  while (phase_ < phase) {
    hash_ = StreamHash(hash_.finish());
    phase_ = static_cast<Phase>(static_cast<int>(phase_) + 1);
  }
}

void GeometryHasher::vertices(std::span<const Eigen::Vector3d> vertices) {
  static_assert(sizeof(Eigen::Vector3d) == 24);
  enter(Phase::kVertices);
  hash_.update(vertices.data(), vertices.size() * sizeof(Eigen::Vector3d));
}

void GeometryHasher::triangles(std::span<const std::array<std::uint32_t, 3>> triangles,
                               std::uint32_t first_vertex) {
  enter(Phase::kTriangles);
  std::array<std::uint32_t, 3 * 256> moved{};
  for (std::size_t at = 0; at < triangles.size(); at += 256) {
    const std::size_t n = std::min<std::size_t>(256, triangles.size() - at);
    for (std::size_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) moved[3 * k + c] = triangles[at + k][c] + first_vertex;
    hash_.update(moved.data(), n * 12);
  }
  triangles_ += triangles.size();
}

void GeometryHasher::obstacles(std::span<const std::uint32_t> obstacle_of_triangle) {
  enter(Phase::kObstacles);
  hash_.update(obstacle_of_triangle.data(), obstacle_of_triangle.size() * 4);
}

void GeometryHasher::obstacle(std::uint32_t obstacle, std::size_t triangle_count) {
  std::array<std::uint32_t, 256> ids;
  ids.fill(obstacle);
  for (std::size_t at = 0; at < triangle_count; at += ids.size())
    obstacles(std::span(ids).first(std::min(ids.size(), triangle_count - at)));
}

void GeometryHasher::boundsSolid(std::span<const std::uint8_t> bounds_solid) {
  enter(Phase::kBoundsSolid);
  hash_.update(bounds_solid.data(), bounds_solid.size());
  bounds_fed_ += bounds_solid.size();
}

std::uint64_t GeometryHasher::finish() {
  enter(Phase::kBoundsSolid);
  // As hashInputs: no solid flags at all stands for "every triangle bounds a solid".
  if (bounds_fed_ == 0) hash_.update(&triangles_, sizeof(triangles_));
  return hash_.finish();
}

}  // namespace mkp::collision
