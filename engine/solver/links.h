#pragma once
// Which surfaces each surface exchanges light with, found by rays before the first shot and
// kept for the whole solve (the top-level links), and, with --links all, the refined
// interactions of each shooter kept for its later shots.
#include "engine/solver/solve_stats.h"
#include "engine/solver/solver_mesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rad {

// A refined interaction kept for reuse: the receiver element gathers `kernel` times the source
// element's radiosity (the kernel is the receiver-averaged form factor to the source element
// with its visibility: irradiance per unit radiosity).
struct StoredLink {
  int32_t receiver_element = 0;
  int32_t source_element = 0;
  double kernel = 0.0;
};
// The links of one source to one receiver surface.
struct ReceiverLinks {
  uint32_t receiver = 0;
  std::vector<StoredLink> links;
};
size_t linkBytes(const std::vector<ReceiverLinks>& links);
// Receivers that nothing reached take no memory.
void dropEmpty(std::vector<ReceiverLinks>& links);

struct DiscoveredLinks {
  std::vector<uint32_t> receivers;  // ascending
  std::vector<uint32_t> hits;       // how many of the rays hit each receiver
  uint32_t rays = 0;
  bool enclosed = false;  // (almost) every ray hit a receiving side: no light leaves the scene
};

class LinkSet {
 public:
  explicit LinkSet(SolverMesh& mesh);

  // The surfaces `surface` sends light to, from the store or found now with `rays` link rays
  // (linkRays). With mutual links (mutual_link_share > 0) every surface's list is found at the
  // first call (findMutual), with the option's link_rays each.
  const std::vector<uint32_t>& of(uint32_t surface, int rays);
  const std::vector<uint32_t>& of(uint32_t surface) { return of(surface, mesh_.options.link_rays); }
  // What `surface`'s own rays find now (--links none: at every shot, kept nowhere).
  DiscoveredLinks discover(uint32_t surface, int rays) const;
  DiscoveredLinks discover(uint32_t surface) const { return discover(surface, mesh_.options.link_rays); }
  // Every ray of the surface hit a receiving side (known once `of` has run for it).
  bool enclosed(uint32_t surface) const { return enclosed_[surface]; }
  bool known(uint32_t surface) const { return known_[surface]; }
  // The list `of` gave, for a surface that is known.
  const std::vector<uint32_t>& knownLinks(uint32_t surface) const { return links_[surface]; }
  size_t total() const { return total_links_; }

 private:
  // Every surface's link list, found at once and made mutual (see the .cpp), into the store;
  // nothing when the store has them all already (a resumed bake).
  void findMutual();

  SolverMesh& mesh_;
  std::vector<std::vector<uint32_t>> links_;  // per surface, loaded from the store
  std::vector<bool> known_;
  bool links_found_ = false;    // findMutual has run or the store had every list
  std::vector<char> enclosed_;  // per surface, with links_
  size_t total_links_ = 0;
};

// How many link rays a shooter of `shot_lm` casts when the bake injected `injected_lm`: enough
// that a receiver which would take a tenth of the oracle's tolerance from the shot is found with
// probability 95% (3 expected hits), and at least the option's link_rays. A fixed 2,048 found
// 238 of the 1,046 surfaces a classroom's luminaire lights: 6% of its light fell on none.
int linkRays(const BakeOptions& options, double shot_lm, double injected_lm);

// Kept links taken out of one solve for another on the same frozen mesh (light groups).
struct KeptLinkTable {
  std::vector<std::vector<ReceiverLinks>> kept;  // per shooter surface
  std::vector<bool> known;
};

// --links all: each surface's refined interactions, kept after its first shot of a pass. Their
// bytes count in the mesh's (SolverMesh::kept_link_bytes).
class KeptLinks {
 public:
  explicit KeptLinks(SolverMesh& mesh) : mesh_(mesh) { clear(); }
  void clear();
  // Hands the kept links over (this is left empty) or takes over another solve's; the mesh
  // must be the same one, frozen.
  KeptLinkTable release();
  void adopt(KeptLinkTable table);
  bool known(uint32_t shooter) const { return known_[shooter]; }
  const std::vector<ReceiverLinks>& of(uint32_t shooter) const { return kept_[shooter]; }
  // Keeps a shooter's links (those that reached something) and records the largest set held.
  void keep(uint32_t shooter, std::vector<ReceiverLinks> links, SolveStats& stats);

 private:
  SolverMesh& mesh_;
  std::vector<std::vector<ReceiverLinks>> kept_;
  std::vector<bool> known_;
  size_t count_ = 0;
};

}  // namespace rad
