#include "interaction/lanelet_map.h"

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "core/atomic_file.h"
#include "core/error.h"

namespace aida::interaction {
namespace {

using geometry::Point;

constexpr double kCoincident_m = 1e-4;

// Line numbers for XML elements: pugixml gives byte offsets; map them to 1-based lines.
class LineIndex {
 public:
  explicit LineIndex(const std::string& text) {
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') newline_offsets_.push_back(i);
    }
  }
  long LineOf(std::ptrdiff_t offset) const {
    return static_cast<long>(std::lower_bound(newline_offsets_.begin(), newline_offsets_.end(),
                                              static_cast<std::size_t>(offset)) -
                             newline_offsets_.begin()) +
           1;
  }

 private:
  std::vector<std::size_t> newline_offsets_;
};

class MapParser {
 public:
  MapParser(const std::filesystem::path& path, LatLon origin) : source_(path.string()), projector_(origin) {
    text_ = ReadWholeFile(path);
    lines_ = std::make_unique<LineIndex>(text_);
  }

  LaneletMap Run() {
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed = doc.load_buffer(text_.data(), text_.size());
    if (!parsed) {
      throw InputError({source_, lines_->LineOf(parsed.offset), ""}, std::string("malformed XML: ") + parsed.description());
    }
    const pugi::xml_node osm = doc.child("osm");
    if (!osm) throw InputError({source_, 1, "osm"}, "not an OSM file: no <osm> root element");
    LaneletMap map;
    map.source = source_;
    ReadNodes(osm);
    map.num_nodes = static_cast<int>(nodes_.size());
    ReadWays(osm, map);
    ReadLanelets(osm, map);
    return map;
  }

 private:
  [[noreturn]] void Fail(const pugi::xml_node& element, const std::string& field, const std::string& message) const {
    throw InputError({source_, lines_->LineOf(element.offset_debug()), field}, message);
  }

  long RequireId(const pugi::xml_node& element, const char* attribute = "id") const {
    const pugi::xml_attribute a = element.attribute(attribute);
    if (!a) Fail(element, attribute, std::string("<") + element.name() + "> without '" + attribute + "'");
    char* end = nullptr;
    const long id = std::strtol(a.value(), &end, 10);
    if (end == a.value() || *end != '\0') Fail(element, attribute, std::string("not an integer id: '") + a.value() + "'");
    return id;
  }

  double RequireFinite(const pugi::xml_node& element, const char* attribute) const {
    const pugi::xml_attribute a = element.attribute(attribute);
    if (!a) Fail(element, attribute, "node " + std::to_string(RequireId(element)) + " without '" + attribute + "'");
    char* end = nullptr;
    const double v = std::strtod(a.value(), &end);
    if (end == a.value() || *end != '\0' || !std::isfinite(v)) {
      Fail(element, attribute, "node " + std::to_string(RequireId(element)) + ": not a finite number: '" + a.value() + "'");
    }
    return v;
  }

  void ReadNodes(const pugi::xml_node& osm) {
    for (const pugi::xml_node node : osm.children("node")) {
      const long id = RequireId(node);
      const double lat = RequireFinite(node, "lat");
      const double lon = RequireFinite(node, "lon");
      // UTM is defined for latitudes -80..84 (the poles use UPS); beyond, the projection is not the map.
      if (lat < -80 || lat > 84) Fail(node, "lat", "node " + std::to_string(id) + ": latitude " + node.attribute("lat").value() + " is outside UTM's -80..84");
      if (lon < -180 || lon > 180) Fail(node, "lon", "node " + std::to_string(id) + ": longitude " + node.attribute("lon").value() + " is outside -180..180");
      const MapXY xy = projector_.Forward({lat, lon});
      if (!nodes_.emplace(id, Point(xy.x_m, xy.y_m)).second) Fail(node, "id", "duplicate node id " + std::to_string(id));
    }
  }

  static std::string Tag(const pugi::xml_node& element, const char* key) {
    for (const pugi::xml_node tag : element.children("tag")) {
      if (std::strcmp(tag.attribute("k").value(), key) == 0) return tag.attribute("v").value();
    }
    return {};
  }

  void ReadWays(const pugi::xml_node& osm, LaneletMap& map) {
    for (const pugi::xml_node way : osm.children("way")) {
      LineString line;
      line.id = RequireId(way);
      line.type = Tag(way, "type");
      line.subtype = Tag(way, "subtype");
      for (const pugi::xml_node nd : way.children("nd")) {
        const long ref = RequireId(nd, "ref");
        const auto it = nodes_.find(ref);
        if (it == nodes_.end()) {
          Fail(nd, "ref", "way " + std::to_string(line.id) + " references missing node " + std::to_string(ref));
        }
        line.node_ids.push_back(ref);
        line.points_m.push_back(it->second);
      }
      if (!way_index_.emplace(line.id, map.ways.size()).second) Fail(way, "id", "duplicate way id " + std::to_string(line.id));
      way_lines_.push_back(lines_->LineOf(way.offset_debug()));
      map.ways.push_back(std::move(line));
    }
  }

  // A way used as a lanelet bound: at least two points, no zero-length segment.
  const LineString& RequireBound(const pugi::xml_node& relation, long lanelet_id, long way_id, const char* role,
                                 const LaneletMap& map) const {
    const auto it = way_index_.find(way_id);
    if (it == way_index_.end()) {
      Fail(relation, role, "lanelet " + std::to_string(lanelet_id) + " references missing way " + std::to_string(way_id));
    }
    const LineString& line = map.ways[it->second];
    const InputLocation where{source_, way_lines_[it->second], role};
    if (line.points_m.size() < 2) {
      throw InputError(where, "way " + std::to_string(way_id) + " (" + role + " bound of lanelet " +
                                  std::to_string(lanelet_id) + ") has fewer than two points");
    }
    for (std::size_t i = 1; i < line.points_m.size(); ++i) {
      if ((line.points_m[i] - line.points_m[i - 1]).norm() < kCoincident_m) {
        throw InputError(where, "way " + std::to_string(way_id) + " (" + role + " bound of lanelet " +
                                    std::to_string(lanelet_id) + ") has a zero-length segment between nodes " +
                                    std::to_string(line.node_ids[i - 1]) + " and " + std::to_string(line.node_ids[i]));
      }
    }
    return line;
  }

  void ReadLanelets(const pugi::xml_node& osm, LaneletMap& map) {
    std::unordered_map<long, int> seen;
    for (const pugi::xml_node relation : osm.children("relation")) {
      const long id = RequireId(relation);
      if (!seen.emplace(id, 0).second) Fail(relation, "id", "duplicate relation id " + std::to_string(id));
      if (Tag(relation, "type") != "lanelet") continue;
      long left = 0, right = 0;
      int num_left = 0, num_right = 0;
      for (const pugi::xml_node member : relation.children("member")) {
        const std::string role = member.attribute("role").value();
        if (role == "left") {
          left = RequireId(member, "ref");
          ++num_left;
        } else if (role == "right") {
          right = RequireId(member, "ref");
          ++num_right;
        }
      }
      if (num_left != 1) Fail(relation, "left", "lanelet " + std::to_string(id) + " needs exactly one 'left' bound, has " + std::to_string(num_left));
      if (num_right != 1) Fail(relation, "right", "lanelet " + std::to_string(id) + " needs exactly one 'right' bound, has " + std::to_string(num_right));
      const LineString& left_line = RequireBound(relation, id, left, "left", map);
      const LineString& right_line = RequireBound(relation, id, right, "right", map);
      map.lanelets.push_back(BuildLanelet(id, Tag(relation, "subtype"), left_line, right_line));
    }
  }

  static Lanelet BuildLanelet(long id, std::string subtype, const LineString& left_line, const LineString& right_line) {
    Lanelet l;
    l.id = id;
    l.subtype = std::move(subtype);
    l.left_way_id = left_line.id;
    l.right_way_id = right_line.id;
    l.left_m = left_line.points_m;
    l.right_m = right_line.points_m;
    std::vector<long> left_nodes = left_line.node_ids, right_nodes = right_line.node_ids;
    // lanelet2's rule: the right bound runs the way the left does.
    const double same = (l.left_m.front() - l.right_m.front()).norm() + (l.left_m.back() - l.right_m.back()).norm();
    const double flipped = (l.left_m.front() - l.right_m.back()).norm() + (l.left_m.back() - l.right_m.front()).norm();
    if (flipped < same) {
      std::reverse(l.right_m.begin(), l.right_m.end());
      std::reverse(right_nodes.begin(), right_nodes.end());
    }
    // The left bound must lie on the left of the driving direction. Then the ring "left bound, then right
    // bound reversed" runs clockwise (negative area); a positive area means the roles imply the opposite
    // driving direction, so both bounds are reversed.
    std::vector<Point> ring = l.left_m;
    ring.insert(ring.end(), l.right_m.rbegin(), l.right_m.rend());
    if (geometry::SignedArea(ring.data(), static_cast<int>(ring.size())) > 0) {
      std::reverse(l.left_m.begin(), l.left_m.end());
      std::reverse(l.right_m.begin(), l.right_m.end());
      std::reverse(left_nodes.begin(), left_nodes.end());
      std::reverse(right_nodes.begin(), right_nodes.end());
    }
    l.left_first_node = left_nodes.front();
    l.left_last_node = left_nodes.back();
    l.right_first_node = right_nodes.front();
    l.right_last_node = right_nodes.back();
    l.centreline_m = CentrelineOfBounds(l.left_m, l.right_m);
    // Counter-clockwise polygon: right bound forward, then left bound backward.
    l.polygon_m = l.right_m;
    l.polygon_m.insert(l.polygon_m.end(), l.left_m.rbegin(), l.left_m.rend());
    for (const Point& p : l.polygon_m) l.box.Extend(p);
    return l;
  }

  std::string source_;
  UtmProjector projector_;
  std::string text_;
  std::unique_ptr<LineIndex> lines_;
  std::unordered_map<long, Point> nodes_;
  std::unordered_map<long, std::size_t> way_index_;
  std::vector<long> way_lines_;
};

// Point at arc-length fraction `f` of a polyline with cumulative lengths `cum`.
Point AtFraction(const std::vector<Point>& line, const std::vector<double>& cum, double f) {
  const double target = f * cum.back();
  const auto it = std::upper_bound(cum.begin(), cum.end(), target);
  const std::size_t k = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - cum.begin(), 1), line.size() - 1);
  const double seg = cum[k] - cum[k - 1];
  const double t = seg > 0 ? (target - cum[k - 1]) / seg : 0.0;
  return line[k - 1] + std::clamp(t, 0.0, 1.0) * (line[k] - line[k - 1]);
}

std::vector<double> CumulativeLength(const std::vector<Point>& line) {
  std::vector<double> cum(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) cum[i] = cum[i - 1] + (line[i] - line[i - 1]).norm();
  return cum;
}

}  // namespace

std::vector<Point> CentrelineOfBounds(const std::vector<Point>& left, const std::vector<Point>& right) {
  std::vector<Point> centre;
  if (left.size() == right.size()) {
    for (std::size_t i = 0; i < left.size(); ++i) centre.push_back(0.5 * (left[i] + right[i]));
    return centre;
  }
  const std::vector<double> cl = CumulativeLength(left), cr = CumulativeLength(right);
  const std::size_t n =
      std::max({left.size(), right.size(), static_cast<std::size_t>(std::ceil(std::max(cl.back(), cr.back()))) + 1});
  for (std::size_t i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(n - 1);
    centre.push_back(0.5 * (AtFraction(left, cl, f) + AtFraction(right, cr, f)));
  }
  return centre;
}

LaneletMap ReadLaneletMap(const std::filesystem::path& path, LatLon origin) { return MapParser(path, origin).Run(); }

}  // namespace aida::interaction
