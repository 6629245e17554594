#include "tests/scenes/classroom_circuits.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace rad::scenes {

namespace {

const unsigned char* accessorBytes(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors.at(accessor);
  const auto& v = m.bufferViews.at(a.bufferView);
  return m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset;
}

// An index accessor over `indices`, appended to buffer 0.
int appendIndices(tinygltf::Model& m, const std::vector<uint32_t>& indices) {
  auto& data = m.buffers.at(0).data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = indices.size() * 4;
  view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
  const auto* raw = reinterpret_cast<const unsigned char*>(indices.data());
  data.insert(data.end(), raw, raw + view.byteLength);
  m.bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  accessor.count = indices.size();
  accessor.type = TINYGLTF_TYPE_SCALAR;
  m.accessors.push_back(accessor);
  return static_cast<int>(m.accessors.size()) - 1;
}

}  // namespace

std::filesystem::path writeClassroomCircuits(const std::filesystem::path& out, const std::vector<double>& strengths) {
  const size_t circuits = strengths.size();
  if (circuits != 1 && circuits != 2 && circuits != 4 && circuits != 8)
    throw std::runtime_error("the classroom's lights make 1, 2, 4 or 8 circuits, not " + std::to_string(circuits));
  tinygltf::TinyGLTF gltf;
  tinygltf::Model m;
  std::string err, warn;
  const std::filesystem::path classroom = std::filesystem::path(RADIOSITY_TEST_DATA) / "scenes/classroom.glb";
  if (!gltf.LoadBinaryFromFile(&m, &err, &warn, classroom.string())) throw std::runtime_error(classroom.string() + ": " + err);
  const auto source = std::find_if(m.materials.begin(), m.materials.end(), [](const auto& x) { return x.name == "mgf_5"; });
  const int emissive = static_cast<int>(source - m.materials.begin());
  auto& primitives = m.meshes.at(0).primitives;
  const auto lit = std::find_if(primitives.begin(), primitives.end(), [&](const auto& p) { return p.material == emissive; });
  const tinygltf::Primitive panels = *lit;
  primitives.erase(lit);
  // Copied out: appending the circuits' indices moves the buffer.
  const auto* position_bytes = reinterpret_cast<const float*>(accessorBytes(m, panels.attributes.at("POSITION")));
  const std::vector<float> positions(position_bytes, position_bytes + 3 * m.accessors.at(panels.attributes.at("POSITION")).count);
  const auto* index_bytes = reinterpret_cast<const uint32_t*>(accessorBytes(m, panels.indices));
  const std::vector<uint32_t> indices(index_bytes, index_bytes + m.accessors.at(panels.indices).count);
  const size_t triangles = indices.size() / 3;
  // (row, side) of each triangle's centroid; a stable sort keeps a panel's two triangles together.
  const auto placeOf = [&](size_t t) {
    double x = 0.0, z = 0.0;
    for (int k = 0; k < 3; ++k) {
      x += positions[3 * indices[3 * t + k]];
      z += positions[3 * indices[3 * t + k] + 2];
    }
    return std::pair{z > 0.0, x > 0.0};
  };
  std::vector<size_t> order(triangles);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return placeOf(a) < placeOf(b); });
  if (triangles % circuits != 0) throw std::runtime_error("the classroom's panels do not divide into the circuits");
  const double strength = source->extensions.at("KHR_materials_emissive_strength").Get("emissiveStrength").GetNumberAsDouble();
  const tinygltf::Material panel_material = *source;
  for (size_t c = 0; c < circuits; ++c) {
    std::vector<uint32_t> circuit;
    for (size_t i = c * triangles / circuits; i < (c + 1) * triangles / circuits; ++i)
      for (int k = 0; k < 3; ++k) circuit.push_back(indices[3 * order[i] + k]);
    tinygltf::Material material = panel_material;
    material.name = classroomCircuit(c);
    material.extensions["KHR_materials_emissive_strength"] =
        tinygltf::Value(tinygltf::Value::Object{{"emissiveStrength", tinygltf::Value(strength * strengths[c])}});
    m.materials.push_back(material);
    tinygltf::Primitive p = panels;
    p.indices = appendIndices(m, circuit);
    p.material = static_cast<int>(m.materials.size()) - 1;
    primitives.push_back(p);
  }
  if (!gltf.WriteGltfSceneToFile(&m, out.string(), false, true, false, true))
    throw std::runtime_error("cannot write " + out.string());
  return out;
}

}  // namespace rad::scenes
