#include "engine/solver/links.h"

#include "engine/core/sampling.h"
#include "engine/mesh/surfaces_at.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rad {
namespace {

// Closes an enclosed surface's links record (no surface has this index).
constexpr uint32_t kEnclosedMark = 0xFFFFFFFFu;
constexpr double kEnclosedShare = 2048.0;

}  // namespace

LinkSet::LinkSet(SolverMesh& mesh) : mesh_(mesh) {
  const size_t n = mesh.solution.surfaces.size();
  links_.resize(n);
  known_.assign(n, false);
  enclosed_.assign(n, 0);
}

int linkRays(const BakeOptions& options, double shot_lm, double injected_lm) {
  // 3 expected hits on a receiver of form factor f = 0.1 ε P0 / Φ: n f = 3.
  constexpr double kExpectedHits = 3.0, kToleranceShare = 0.1;
  constexpr int kMostLinkRays = 1 << 18;
  const int least = std::max(16, options.link_rays);
  const double found_share = kToleranceShare * options.oracle_tolerance * injected_lm;
  if (!(shot_lm > 0.0) || !(found_share > 0.0)) return least;
  const double wanted = std::ceil(kExpectedHits * shot_lm / found_share);
  return std::max(least, static_cast<int>(std::min<double>(wanted, kMostLinkRays)));
}

DiscoveredLinks LinkSet::discover(uint32_t surface, int link_rays) const {
  const Surface& s = mesh_.solution.surfaces[surface];
  const Polygon& p = mesh_.polygons[s.polygon];
  std::vector<double> cdf;
  double total = 0.0;
  for (uint32_t ti : p.triangles) {
    total += mesh_.scene.triangles[ti].area();
    cdf.push_back(total);
  }
  Vec3 a, b;
  orthonormalBasis(s.normal, a, b);
  std::vector<uint32_t> seen;  // every hit's receiver, once per ray
  int escaped = 0;
  const int rays = std::max(16, link_rays);
  for (int k = 0; k < rays; ++k) {
    const uint64_t i = static_cast<uint64_t>(k) + 1;
    const double pick = radicalInverse(i, 2) * total;
    const size_t t_index = std::min<size_t>(
        static_cast<size_t>(std::lower_bound(cdf.begin(), cdf.end(), pick) - cdf.begin()), cdf.size() - 1);
    const Triangle& tri = mesh_.scene.triangles[p.triangles[t_index]];
    const double r1 = std::sqrt(radicalInverse(i, 3)), r2 = radicalInverse(i, 5);
    const Vec3 origin = (1.0 - r1) * tri.p[0] + r1 * (1.0 - r2) * tri.p[1] + r1 * r2 * tri.p[2];
    const double u = radicalInverse(i, 7), phi = 2.0 * std::numbers::pi * radicalInverse(i, 11);
    const Vec3 dir = cosineDirection(a, b, s.normal, u, phi);
    const auto hit = mesh_.vis.intersect(origin + mesh_.vis.epsilon() * s.normal, dir, mesh_.vis.epsilon(),
                                    std::numeric_limits<double>::infinity());
    // To the sky, or onto a side that receives nothing.
    if (!hit || mesh_.solution.surface_of[hit->polygon][hit->back ? 1 : 0] < 0) ++escaped;
    if (hit) appendSurfacesAt(mesh_.solution, mesh_.polygons, *hit, seen);
  }
  std::erase(seen, surface);
  std::sort(seen.begin(), seen.end());
  DiscoveredLinks links;
  // Enclosed: fewer escaped than one in kEnclosedShare, the evidence 2,048 rays with none out give.
  // Of the many rays a bright shooter casts, a few graze past a wall from a point closer to it
  // than the rays' start offset (66 shots of a triangulated closed box were called open).
  links.enclosed = static_cast<double>(escaped) * kEnclosedShare < static_cast<double>(rays);
  links.rays = static_cast<uint32_t>(rays);
  for (size_t i = 0; i < seen.size();) {
    size_t j = i;
    while (j < seen.size() && seen[j] == seen[i]) ++j;
    links.receivers.push_back(seen[i]);
    links.hits.push_back(static_cast<uint32_t>(j - i));
    i = j;
  }
  return links;
}

// A shooter's rays find the surfaces it sees with a probability of their solid angle, so a
// thin surface (a 1 mm strip along a room's corner, a desk's edge) escapes most other
// surfaces' rays; its own rays find the large surfaces around it. Exchange is mutual (F_ij A_i
// = F_ji A_j), so each list gets the surfaces whose rays found it: every surface's receivers,
// found before the first shot, whatever order the surfaces shoot in.
void LinkSet::findMutual() {
  links_found_ = true;
  const auto n = static_cast<uint32_t>(mesh_.solution.surfaces.size());
  bool stored = true;
  for (uint32_t s = 0; s < n && stored; ++s) stored = mesh_.store.contains({storage::RecordKind::links, s});
  if (stored) return;
  std::vector<DiscoveredLinks> found(n);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 1), [&](const tbb::blocked_range<uint32_t>& range) {
    for (uint32_t s = range.begin(); s != range.end(); ++s) found[s] = discover(s);
  });
  std::vector<std::vector<uint32_t>> mutual(n);
  for (uint32_t s = 0; s < n; ++s)
    for (size_t k = 0; k < found[s].receivers.size(); ++k) {
      const uint32_t r = found[s].receivers[k];
      mutual[s].push_back(r);
      // r lights s through a share of s's sky about that of s's rays hitting it; below the
      // option's share the reverse link is left to r's own rays (each costs a transfer at every
      // shot of r: at 0.01 the classroom bake takes three times as long).
      if (found[s].hits[k] >= mesh_.options.mutual_link_share * found[s].rays) mutual[r].push_back(s);
    }
  for (uint32_t s = 0; s < n; ++s) {
    std::vector<uint32_t>& record = mutual[s];
    std::sort(record.begin(), record.end());
    record.erase(std::unique(record.begin(), record.end()), record.end());
    if (found[s].enclosed) record.push_back(kEnclosedMark);
    mesh_.store.put({storage::RecordKind::links, s}, toBytes(record.data(), record.size() * sizeof(uint32_t)));
  }
}

const std::vector<uint32_t>& LinkSet::of(uint32_t surface, int rays) {
  if (!links_found_ && mesh_.options.mutual_link_share > 0.0) findMutual();
  if (!known_[surface]) {
    const storage::RecordKey key{storage::RecordKind::links, surface};
    // The record is the receivers' indices, then kEnclosedMark when the surface is enclosed.
    if (auto bytes = mesh_.store.get(key)) {
      links_[surface].resize(bytes->size() / sizeof(uint32_t));
      // A surface that sees nothing has an empty record (and memcpy no null pointers).
      if (!links_[surface].empty())
        std::memcpy(links_[surface].data(), bytes->data(), links_[surface].size() * sizeof(uint32_t));
      enclosed_[surface] = !links_[surface].empty() && links_[surface].back() == kEnclosedMark;
      if (enclosed_[surface]) links_[surface].pop_back();
    } else {
      DiscoveredLinks found = discover(surface, rays);
      links_[surface] = std::move(found.receivers);
      enclosed_[surface] = found.enclosed;
      std::vector<uint32_t> record = links_[surface];
      if (found.enclosed) record.push_back(kEnclosedMark);
      mesh_.store.put(key, toBytes(record.data(), record.size() * sizeof(uint32_t)));
    }
    known_[surface] = true;
    total_links_ += links_[surface].size();
  }
  return links_[surface];
}

size_t linkBytes(const std::vector<ReceiverLinks>& links) {
  size_t bytes = links.capacity() * sizeof(ReceiverLinks);
  for (const auto& r : links) bytes += r.links.capacity() * sizeof(StoredLink);
  return bytes;
}

// Receivers that nothing reached take no memory.
void dropEmpty(std::vector<ReceiverLinks>& links) {
  std::erase_if(links, [](const ReceiverLinks& r) { return r.links.empty(); });
  links.shrink_to_fit();
}

size_t linkCount(const std::vector<ReceiverLinks>& links) {
  size_t n = 0;
  for (const auto& r : links) n += r.links.size();
  return n;
}

void KeptLinks::clear() {
  const size_t n = mesh_.solution.surfaces.size();
  kept_.assign(n, {});
  known_.assign(n, false);
  count_ = 0;
  mesh_.kept_link_bytes = 0;
}

KeptLinkTable KeptLinks::release() {
  KeptLinkTable table{std::move(kept_), std::move(known_)};
  clear();
  return table;
}

void KeptLinks::adopt(KeptLinkTable table) {
  if (table.kept.size() != kept_.size() || table.known.size() != known_.size())
    throw std::logic_error("kept links of another mesh");
  kept_ = std::move(table.kept);
  known_ = std::move(table.known);
  count_ = 0;
  mesh_.kept_link_bytes = 0;
  for (const auto& links : kept_) {
    count_ += linkCount(links);
    mesh_.kept_link_bytes += linkBytes(links);
  }
}

void KeptLinks::keep(uint32_t shooter, std::vector<ReceiverLinks> links, SolveStats& stats) {
  dropEmpty(links);
  count_ += linkCount(links);
  mesh_.kept_link_bytes += linkBytes(links);
  kept_[shooter] = std::move(links);
  known_[shooter] = true;
  stats.stored_links = std::max(stats.stored_links, count_);
  stats.stored_link_bytes = std::max(stats.stored_link_bytes, mesh_.kept_link_bytes);
}

}  // namespace rad
