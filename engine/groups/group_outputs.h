#pragma once
// What a bake with light groups writes for each group besides its lightmap pages: its element
// store (groups/<name>/store.bin, read by `radiosity illuminance DIR --mix`) and its entry in
// report.json's "light_groups".
#include "engine/groups/light_group_solve.h"
#include "engine/output/exr_pages.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace rad {

// "groups/<folder>/store.bin", relative to the bake folder (LightGroup::folder).
std::string groupStoreUri(const std::string& folder);

void writeGroupStores(const std::filesystem::path& out_dir, const std::vector<GroupAnswer>& groups);

// One entry per group: its members and sources, its solve, its files and `lighting[g]` (the
// grids' statistics it gives, engine/lighting/lighting_report.h).
nlohmann::json lightGroupsJson(const std::vector<GroupAnswer>& groups, const std::vector<LightmapGroupPages>& pages,
                               const std::vector<nlohmann::json>& lighting);

// report.json's "light_group_links": the frozen all-on solve whose kept links the groups share.
nlohmann::json groupLinksJson(const GroupLinksRecord& record);

// One entry per light scene: its weights and its grids' statistics (from `groups_json`, the
// entries lightGroupsJson made).
nlohmann::json lightScenesJson(const std::vector<LightScene>& scenes, const nlohmann::json& groups_json);

}  // namespace rad
