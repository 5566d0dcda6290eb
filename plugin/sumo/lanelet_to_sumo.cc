#include "sumo/lanelet_to_sumo.h"


#include <unistd.h>

#include <pugixml.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <ostream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "geometry/polyline.h"
#include "sumo/netconvert.h"


namespace aida::sumo {
namespace {

namespace fs = std::filesystem;
using geometry::DistanceToPolyline;
using geometry::Point;
using geometry::PolylineLength;
using interaction::Lanelet;

// Junction end points this close to the line through the two extreme ones make a straight cross-section.
constexpr double kCollinear_m = 1e-3;

// Two polylines in the same direction are one line: same end points, every vertex of each near the other.
bool Coincident(const std::vector<Point>& a, const std::vector<Point>& b) {
  if ((a.front() - b.front()).norm() > kCoincidentBound_m || (a.back() - b.back()).norm() > kCoincidentBound_m) {
    return false;
  }
  for (const Point& p : a) {
    if (DistanceToPolyline(p, b) > kCoincidentBound_m) return false;
  }
  for (const Point& p : b) {
    if (DistanceToPolyline(p, a) > kCoincidentBound_m) return false;
  }
  return true;
}

// True when `b` lies immediately left of `a` in the same direction: a's left bound is b's right bound.
bool LiesLeftOf(const Lanelet& a, const Lanelet& b) {
  if (a.left_way_id == b.right_way_id && a.left_first_node == b.right_first_node &&
      a.left_last_node == b.right_last_node) {
    return true;
  }
  geometry::Aabb box_a = a.box, box_b = b.box;
  box_a.Extend(a.box.min - Point::Constant(kCoincidentBound_m));
  box_a.Extend(a.box.max + Point::Constant(kCoincidentBound_m));
  return box_a.Overlaps(box_b) && Coincident(a.left_m, b.right_m);
}

// Mean width: area between the bounds over the centreline length. The ring "left bound, then right bound
// reversed" runs clockwise when the left bound lies on the left (interaction/lanelet_map.h).
double MeanWidth(const Lanelet& l) {
  std::vector<Point> ring = l.left_m;
  ring.insert(ring.end(), l.right_m.rbegin(), l.right_m.rend());
  return -geometry::SignedArea(ring.data(), static_cast<int>(ring.size())) / PolylineLength(l.centreline_m);
}

class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int Find(int i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void Join(int a, int b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<int> parent_;
};

struct Edge {
  std::string id;
  std::vector<int> lanelets;  // indices into map.lanelets, rightmost first
  int from = -1, to = -1;     // junction indices
};

struct Junction {
  std::string id;
  std::vector<Point> points;  // end points of the bounds meeting here
  Point position = Point::Zero();
  std::vector<Point> shape;
};

struct Connection {
  int from_edge, from_lane, to_edge, to_lane;
};

// A segment across the road when the end points lie on one line (a plain continuation), else their convex
// hull (counter-clockwise, Andrew's monotone chain). Lanes ending on the shape's boundary are not cut.
std::vector<Point> JunctionShape(std::vector<Point> points) {
  std::size_t ia = 0, ib = 0;
  double widest = -1;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j) {
      const double d = (points[i] - points[j]).norm();
      if (d > widest) {
        widest = d;
        ia = i;
        ib = j;
      }
    }
  }
  const Point a = points[ia], b = points[ib];
  const Point axis = (b - a).normalized();
  bool collinear = true;
  for (const Point& p : points) {
    const Point r = p - a;
    collinear = collinear && std::abs(axis.x() * r.y() - axis.y() * r.x()) <= kCollinear_m;
  }
  if (collinear) return {a, b};
  std::sort(points.begin(), points.end(),
            [](const Point& p, const Point& q) { return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y()); });
  const auto cross = [](const Point& o, const Point& p, const Point& q) {
    return (p - o).x() * (q - o).y() - (p - o).y() * (q - o).x();
  };
  std::vector<Point> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

std::string Shape(const std::vector<Point>& line) {
  std::string s;
  char buffer[64];
  for (const Point& p : line) {
    std::snprintf(buffer, sizeof buffer, "%s%.6f,%.6f", s.empty() ? "" : " ", p.x(), p.y());
    s += buffer;
  }
  return s;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6f", value);
  return buffer;
}

// Base of the companion files: "dir/name.net.xml" -> "dir/name".
fs::path BaseOf(const fs::path& net_file) {
  const std::string name = net_file.filename().string();
  const std::string suffix = ".net.xml";
  if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return net_file.parent_path() / name.substr(0, name.size() - suffix.size());
  }
  return net_file.parent_path() / net_file.stem();
}

class Converter {
 public:
  Converter(const interaction::LaneletMap& map, const LaneletToSumoOptions& options) : map_(map), options_(options) {}

  LaneletNetwork Run(const fs::path& net_file) {
    if (map_.lanelets.empty()) throw InputError({map_.source, 0, "lanelets"}, "the map has no lanelets");
    // netconvert 1.15 aborts on an assertion for a speed <= 0.
    if (!(options_.speed_mps > 0) || !std::isfinite(options_.speed_mps)) {
      throw InputError({map_.source, 0, "speed_mps"},
                       "lane speed must be positive and finite, is " + Number(options_.speed_mps));
    }
    for (const Lanelet& l : map_.lanelets) {
      const double width = MeanWidth(l);
      if (!(width >= kMinLaneWidth_m)) {
        throw InputError({map_.source, 0, "lanelet " + std::to_string(l.id)},
                         "lanelet " + std::to_string(l.id) + ": its bounds give a mean width of " + Number(width) +
                             " m (at least " + Number(kMinLaneWidth_m) +
                             " m needed; are its bounds on top of each other?)");
      }
    }
    BuildEdges();
    BuildJunctions();
    BuildConnections();
    const fs::path base = BaseOf(net_file);
    const fs::path nodes = base.string() + ".nod.xml", edges = base.string() + ".edg.xml",
                   connections = base.string() + ".con.xml", log = base.string() + ".netconvert.log";
    WriteFileAtomically(nodes, [&](std::ostream& out) { WriteNodes(out); });
    WriteFileAtomically(edges, [&](std::ostream& out) { WriteEdges(out); });
    WriteFileAtomically(connections, [&](std::ostream& out) { WriteConnections(out); });

    const fs::path tmp = net_file.string() + ".tmp." + std::to_string(::getpid());
    // SUMO finds its data files (type maps, schemas) under SUMO_HOME; Debian installs them here.
    ::setenv("SUMO_HOME", "/usr/share/sumo", /*overwrite=*/0);
    const std::vector<std::string> argv = {options_.netconvert,
                                           "--node-files",
                                           nodes.string(),
                                           "--edge-files",
                                           edges.string(),
                                           "--connection-files",
                                           connections.string(),
                                           "--output-file",
                                           tmp.string(),
                                           "--no-turnarounds",
                                           "true",
                                           "--offset.disable-normalization",
                                           "true",
                                           "--junctions.corner-detail",
                                           "0",
                                           "--junctions.limit-turn-speed",
                                           "-1",
                                           "--precision",
                                           "3",
                                           "--xml-validation",
                                           "never",
                                           "--output.street-names",
                                           "false",
                                           "--seed",
                                           "1"};
    std::error_code ec;
    try {
      RunNetconvert(argv, log, map_.source);
    } catch (...) {
      fs::remove(tmp, ec);
      throw;
    }
    LaneletNetwork network;
    try {
      network = ReadNetwork(tmp);
    } catch (...) {
      fs::remove(tmp, ec);
      throw;
    }
    fs::rename(tmp, net_file, ec);
    if (ec) {
      fs::remove(tmp, ec);
      throw InputError({net_file.string(), 0, ""}, "cannot rename the temporary network: " + ec.message());
    }
    network.net_file = net_file;
    return network;
  }

 private:
  const Lanelet& L(int i) const { return map_.lanelets[i]; }
  InputLocation At(int lanelet) const { return {map_.source, 0, "lanelet " + std::to_string(L(lanelet).id)}; }

  // Chains of side-by-side lanelets, right to left.
  void BuildEdges() {
    const int n = static_cast<int>(map_.lanelets.size());
    std::vector<int> left_of(n, -1), right_of(n, -1);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        if (a == b || !LiesLeftOf(L(a), L(b))) continue;
        if (left_of[a] >= 0) {
          throw InputError(At(a), "lanelets " + std::to_string(L(left_of[a]).id) + " and " + std::to_string(L(b).id) +
                                      " both lie immediately left of lanelet " + std::to_string(L(a).id));
        }
        if (right_of[b] >= 0) {
          throw InputError(At(b), "lanelets " + std::to_string(L(right_of[b]).id) + " and " + std::to_string(L(a).id) +
                                      " both lie immediately right of lanelet " + std::to_string(L(b).id));
        }
        left_of[a] = b;
        right_of[b] = a;
      }
    }
    edge_of_.assign(n, -1);
    lane_of_.assign(n, -1);
    for (int start = 0; start < n; ++start) {
      if (right_of[start] >= 0) continue;
      Edge edge;
      edge.id = "ll";
      for (int i = start; i >= 0; i = left_of[i]) {
        AIDA_ASSERT(edge_of_[i] < 0, "a left-neighbour chain visits a lanelet twice");
        edge_of_[i] = static_cast<int>(edges_.size());
        lane_of_[i] = static_cast<int>(edge.lanelets.size());
        edge.lanelets.push_back(i);
        edge.id += "_" + std::to_string(L(i).id);
      }
      edges_.push_back(std::move(edge));
    }
    for (int i = 0; i < n; ++i) {
      // Only a ring of lanelets each left of the next (impossible in a planar map) has no rightmost member.
      if (edge_of_[i] < 0)
        throw InputError(At(i), "lanelet " + std::to_string(L(i).id) + " lies in a ring of left neighbours");
    }
  }

  // Edge ends that share a bound node are one junction: end 2e is edge e's start, 2e + 1 its end.
  void BuildJunctions() {
    const int num_ends = 2 * static_cast<int>(edges_.size());
    DisjointSets sets(num_ends);
    std::map<long, int> end_of_node;
    const auto add = [&](long node, int end) {
      const auto [it, inserted] = end_of_node.emplace(node, end);
      if (!inserted) sets.Join(end, it->second);
    };
    for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
      for (int i : edges_[e].lanelets) {
        add(L(i).left_first_node, 2 * e);
        add(L(i).right_first_node, 2 * e);
        add(L(i).left_last_node, 2 * e + 1);
        add(L(i).right_last_node, 2 * e + 1);
      }
    }
    std::map<int, int> junction_of_root;
    for (int end = 0; end < num_ends; ++end) {
      const auto [it, inserted] = junction_of_root.emplace(sets.Find(end), static_cast<int>(junctions_.size()));
      if (inserted) junctions_.push_back({"j" + std::to_string(junctions_.size()), {}, Point::Zero(), {}});
      Edge& edge = edges_[end / 2];
      Junction& junction = junctions_[it->second];
      for (int i : edge.lanelets) {
        const bool start = end % 2 == 0;
        junction.points.push_back(start ? L(i).left_m.front() : L(i).left_m.back());
        junction.points.push_back(start ? L(i).right_m.front() : L(i).right_m.back());
      }
      (end % 2 == 0 ? edge.from : edge.to) = it->second;
    }
    for (const Edge& edge : edges_) {
      if (edge.from == edge.to) {
        throw InputError(At(edge.lanelets.front()), "lanelet " + std::to_string(L(edge.lanelets.front()).id) +
                                                        " starts and ends at the same junction (a loop)");
      }
    }
    for (Junction& j : junctions_) {
      j.shape = JunctionShape(j.points);
      j.position = Point::Zero();
      for (const Point& p : j.shape) j.position += p / static_cast<double>(j.shape.size());
    }
  }

  // One connection per succession: b follows a when b's first bound nodes are a's last ones.
  void BuildConnections() {
    std::map<std::pair<long, long>, std::vector<int>> starting_at;
    for (int i = 0; i < static_cast<int>(map_.lanelets.size()); ++i) {
      starting_at[{L(i).left_first_node, L(i).right_first_node}].push_back(i);
    }
    for (int a = 0; a < static_cast<int>(map_.lanelets.size()); ++a) {
      const auto it = starting_at.find({L(a).left_last_node, L(a).right_last_node});
      if (it == starting_at.end()) continue;
      for (int b : it->second) {
        AIDA_ASSERT(edges_[edge_of_[a]].to == edges_[edge_of_[b]].from, "successor edges meet at one junction");
        connections_.push_back({edge_of_[a], lane_of_[a], edge_of_[b], lane_of_[b]});
      }
    }
  }

  void WriteNodes(std::ostream& out) const {
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- from " << map_.source
        << " by aida lanelet_to_sumo -->\n<nodes>\n";
    for (const Junction& j : junctions_) {
      out << "  <node id=\"" << j.id << "\" x=\"" << Number(j.position.x()) << "\" y=\"" << Number(j.position.y())
          << "\" type=\"priority\" shape=\"" << Shape(j.shape) << "\"/>\n";
    }
    out << "</nodes>\n";
  }

  void WriteEdges(std::ostream& out) const {
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- from " << map_.source
        << " by aida lanelet_to_sumo -->\n<edges>\n";
    for (const Edge& e : edges_) {
      const std::vector<Point> axis =
          interaction::CentrelineOfBounds(L(e.lanelets.back()).left_m, L(e.lanelets.front()).right_m);
      out << "  <edge id=\"" << e.id << "\" from=\"" << junctions_[e.from].id << "\" to=\"" << junctions_[e.to].id
          << "\" numLanes=\"" << e.lanelets.size() << "\" speed=\"" << Number(options_.speed_mps)
          << "\" spreadType=\"center\" shape=\"" << Shape(axis) << "\">\n";
      for (std::size_t k = 0; k < e.lanelets.size(); ++k) {
        const Lanelet& l = L(e.lanelets[k]);
        out << "    <lane index=\"" << k << "\" width=\"" << Number(MeanWidth(l)) << "\" shape=\""
            << Shape(l.centreline_m) << "\"/>  <!-- lanelet " << l.id << " -->\n";
      }
      out << "  </edge>\n";
    }
    out << "</edges>\n";
  }

  // Every lanelet succession, and a <delete> for every other pair of edges meeting at a junction so that
  // netconvert guesses nothing.
  void WriteConnections(std::ostream& out) const {
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- from " << map_.source
        << " by aida lanelet_to_sumo -->\n<connections>\n";
    std::set<std::pair<int, int>> connected;
    for (const Connection& c : connections_) {
      connected.insert({c.from_edge, c.to_edge});
      out << "  <connection from=\"" << edges_[c.from_edge].id << "\" to=\"" << edges_[c.to_edge].id << "\" fromLane=\""
          << c.from_lane << "\" toLane=\"" << c.to_lane << "\"/>\n";
    }
    for (int a = 0; a < static_cast<int>(edges_.size()); ++a) {
      for (int b = 0; b < static_cast<int>(edges_.size()); ++b) {
        if (edges_[a].to == edges_[b].from && !connected.count({a, b})) {
          out << "  <delete from=\"" << edges_[a].id << "\" to=\"" << edges_[b].id << "\"/>\n";
        }
      }
    }
    out << "</connections>\n";
  }

  LaneletNetwork ReadNetwork(const fs::path& net) const {
    pugi::xml_document doc;
    const pugi::xml_parse_result parsed = doc.load_file(net.c_str());
    if (!parsed)
      throw InputError({map_.source, 0, "netconvert"},
                       "netconvert wrote an unreadable network: " + std::string(parsed.description()));
    LaneletNetwork network;
    std::map<std::string, int> lanelet_of_lane_id;
    for (const Edge& e : edges_) {
      for (std::size_t k = 0; k < e.lanelets.size(); ++k)
        lanelet_of_lane_id[e.id + "_" + std::to_string(k)] = e.lanelets[k];
    }
    const pugi::xml_node root = doc.child("net");
    for (const pugi::xml_node edge : root.children("edge")) {
      if (!std::string(edge.attribute("function").value()).empty()) continue;  // internal lanes
      for (const pugi::xml_node lane : edge.children("lane")) {
        SumoLane l;
        l.id = lane.attribute("id").value();
        l.edge_id = edge.attribute("id").value();
        l.index = lane.attribute("index").as_int();
        l.length_m = lane.attribute("length").as_double();
        l.width_m = lane.attribute("width").as_double();
        std::vector<Point> shape;
        std::istringstream points(lane.attribute("shape").value());
        for (std::string xy; points >> xy;) {
          double x = 0, y = 0;
          if (std::sscanf(xy.c_str(), "%lf,%lf", &x, &y) == 2) shape.emplace_back(x, y);
        }
        l.shape_length_m = PolylineLength(shape);
        const auto it = lanelet_of_lane_id.find(l.id);
        if (it != lanelet_of_lane_id.end()) {
          l.lanelet_id = L(it->second).id;
          network.lane_of_lanelet[l.lanelet_id] = l.id;
        }
        network.lanes[l.id] = std::move(l);
      }
      ++network.num_edges;
    }
    for (const auto& [lane_id, lanelet] : lanelet_of_lane_id) {
      if (!network.lanes.count(lane_id)) {
        throw InputError(At(lanelet),
                         "netconvert dropped lane " + lane_id + " of lanelet " + std::to_string(L(lanelet).id));
      }
    }
    for (const pugi::xml_node j : root.children("junction")) {
      if (std::string(j.attribute("type").value()) != "internal") ++network.num_junctions;
    }
    for (const pugi::xml_node c : root.children("connection")) {
      if (c.attribute("from").value()[0] != ':') ++network.num_connections;
    }
    return network;
  }

  const interaction::LaneletMap& map_;
  const LaneletToSumoOptions& options_;
  std::vector<Edge> edges_;
  std::vector<Junction> junctions_;
  std::vector<Connection> connections_;
  std::vector<int> edge_of_, lane_of_;  // per lanelet: edge index and lane index
};

}  // namespace

const SumoLane& LaneletNetwork::LaneOf(long lanelet_id) const {
  const auto it = lane_of_lanelet.find(lanelet_id);
  AIDA_ASSERT(it != lane_of_lanelet.end(), "lanelet not in the converted map");
  return lanes.at(it->second);
}

LaneletNetwork ConvertLaneletMapToSumo(const interaction::LaneletMap& map, const fs::path& net_file,
                                       const LaneletToSumoOptions& options) {
  return Converter(map, options).Run(net_file);
}

}  // namespace aida::sumo
