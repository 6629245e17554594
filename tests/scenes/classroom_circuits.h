#pragma once
// The classroom (tests/data/scenes/classroom.glb) with its one emissive primitive (material
// mgf_5: four ceiling panels of two triangles each) cut into circuits, for light-group tests and
// benchmarks. The triangles are ordered by row (z < 0 first), then side (x < 0 first), and dealt
// into equal consecutive circuits: 2 circuits are the two rows, 4 the panels, 8 the half panels.
// Circuit k is material "circuit_k", its emission × strengths[k].
#include <filesystem>
#include <string>
#include <vector>

namespace rad::scenes {

// Writes the classroom with strengths.size() circuits (1, 2, 4 or 8) to `out` and returns it.
// Throws std::runtime_error when the classroom cannot be read or `out` written.
std::filesystem::path writeClassroomCircuits(const std::filesystem::path& out, const std::vector<double>& strengths);

inline std::string classroomCircuit(size_t k) { return "circuit_" + std::to_string(k); }

}  // namespace rad::scenes
