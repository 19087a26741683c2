// VTK PolyData export read back with a real XML parser (tinyxml2): counts, coordinates, tangents, topology.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <cmath>
#include <fmt/format.h>
#include <sstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/vtk_export.hpp"
#include "sweep/sweep_fixtures.hpp"

namespace mcrsim {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

std::vector<double> numbers(const XMLElement* array) {
  std::vector<double> v;
  std::istringstream in(array->GetText() ? array->GetText() : "");
  for (double x; in >> x;) v.push_back(x);
  return v;
}

const XMLElement* array_named(const XMLElement* parent, const std::string& name) {
  for (const XMLElement* a = parent->FirstChildElement("DataArray"); a; a = a->NextSiblingElement("DataArray")) {
    if (a->Attribute("Name") && name == a->Attribute("Name")) return a;
  }
  return nullptr;
}

const XMLElement* piece_of(XMLDocument& doc, const std::filesystem::path& file) {
  EXPECT_EQ(doc.LoadFile(file.string().c_str()), tinyxml2::XML_SUCCESS) << file;
  const XMLElement* root = doc.FirstChildElement("VTKFile");
  EXPECT_NE(root, nullptr);
  EXPECT_STREQ(root->Attribute("type"), "PolyData");
  return root->FirstChildElement("PolyData")->FirstChildElement("Piece");
}

// Two recorded steps of a 4-node rod on a helix, node frames turned about z by known angles.
TEST(VtkExport, ShapesRoundTripThroughAnXmlParser) {
  const auto dir = test::fresh_dir("");
  std::string csv = "step,t,node,x,y,z,qx,qy,qz,qw\n";
  const double turn[2][4] = {{0, 0.1, 0.2, 0.3}, {0, -0.4, 0.9, 1.7}};
  for (int s = 0; s < 2; ++s) {
    for (int n = 0; n < 4; ++n) {
      const double phi = turn[s][n];
      csv += fmt::format("{},{},{},{},{},{},0,0,{},{}\n", 10 * s, 0.2 * s, n, 0.01 * n, 0.003 * std::sin(n + s),
                         -0.002 * n, std::sin(phi / 2), std::cos(phi / 2));
    }
  }
  test::write_file(dir / "shapes.csv", csv);
  const VtkExport result = export_run_vtk(dir, dir / "vtk");
  EXPECT_EQ(result.frames, 2u);

  XMLDocument pvd;
  ASSERT_EQ(pvd.LoadFile(result.collection.string().c_str()), tinyxml2::XML_SUCCESS);
  std::vector<std::pair<double, std::string>> entries;
  for (const XMLElement* d =
           pvd.FirstChildElement("VTKFile")->FirstChildElement("Collection")->FirstChildElement("DataSet");
       d; d = d->NextSiblingElement("DataSet")) {
    entries.emplace_back(d->DoubleAttribute("timestep"), d->Attribute("file"));
  }
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_DOUBLE_EQ(entries[1].first, 0.2);

  for (int s = 0; s < 2; ++s) {
    XMLDocument doc;
    const XMLElement* piece = piece_of(doc, dir / "vtk" / entries[static_cast<std::size_t>(s)].second);
    ASSERT_NE(piece, nullptr);
    EXPECT_EQ(piece->IntAttribute("NumberOfPoints"), 4);
    EXPECT_EQ(piece->IntAttribute("NumberOfLines"), 1);
    const std::vector<double> points = numbers(piece->FirstChildElement("Points")->FirstChildElement("DataArray"));
    const XMLElement* point_data = piece->FirstChildElement("PointData");
    const std::vector<double> tangent = numbers(array_named(point_data, "tangent"));
    const std::vector<double> index = numbers(array_named(point_data, "arc_length_index"));
    const std::vector<double> arc = numbers(array_named(point_data, "arc_length"));
    const XMLElement* lines = piece->FirstChildElement("Lines");
    const std::vector<double> connectivity = numbers(array_named(lines, "connectivity"));
    const std::vector<double> offsets = numbers(array_named(lines, "offsets"));
    ASSERT_EQ(points.size(), 12u);
    ASSERT_EQ(tangent.size(), 12u);
    EXPECT_EQ(index, (std::vector<double>{0, 1, 2, 3}));
    EXPECT_EQ(connectivity, (std::vector<double>{0, 1, 2, 3}));
    EXPECT_EQ(offsets, (std::vector<double>{4}));
    double length = 0.0;
    for (int n = 0; n < 4; ++n) {
      const auto k = static_cast<std::size_t>(3 * n);
      // The CSV's decimal text and the VTK text read back as the same doubles.
      EXPECT_DOUBLE_EQ(points[k], std::stod(fmt::format("{}", 0.01 * n)));
      EXPECT_DOUBLE_EQ(points[k + 1], std::stod(fmt::format("{}", 0.003 * std::sin(n + s))));
      EXPECT_DOUBLE_EQ(points[k + 2], std::stod(fmt::format("{}", -0.002 * n)));
      // A frame turned by phi about z has its local x axis at (cos phi, sin phi, 0).
      const double phi = turn[s][n];
      EXPECT_NEAR(tangent[k], std::cos(phi), 1e-12);
      EXPECT_NEAR(tangent[k + 1], std::sin(phi), 1e-12);
      EXPECT_NEAR(tangent[k + 2], 0.0, 1e-12);
      if (n > 0)
        length += std::hypot(points[k] - points[k - 3], points[k + 1] - points[k - 2], points[k + 2] - points[k - 1]);
      EXPECT_NEAR(arc[static_cast<std::size_t>(n)], length, 1e-15);
    }
  }
}

TEST(VtkExport, MeshRoundTrip) {
  const auto dir = test::fresh_dir("");
  TriangleMesh tetra;
  tetra.vertices = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.02, 0}, {0, 0, 0.03}};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  write_mesh_vtp(dir / "mesh.vtp", tetra);
  XMLDocument doc;
  const XMLElement* piece = piece_of(doc, dir / "mesh.vtp");
  ASSERT_NE(piece, nullptr);
  EXPECT_EQ(piece->IntAttribute("NumberOfPoints"), 4);
  EXPECT_EQ(piece->IntAttribute("NumberOfPolys"), 4);
  EXPECT_EQ(numbers(piece->FirstChildElement("Points")->FirstChildElement("DataArray")),
            (std::vector<double>{0, 0, 0, 0.01, 0, 0, 0, 0.02, 0, 0, 0, 0.03}));
  const XMLElement* polys = piece->FirstChildElement("Polys");
  EXPECT_EQ(numbers(array_named(polys, "connectivity")), (std::vector<double>{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}));
  EXPECT_EQ(numbers(array_named(polys, "offsets")), (std::vector<double>{3, 6, 9, 12}));
}

TEST(VtkExport, ARecordedRunGivesOneFilePerRecordedStep) {
  const auto dir = test::fresh_dir("");
  const Scene scene = load_scene(test::write_file(dir / "scene.yaml", test::kCantileverScene));
  const RunPlan plan = plan_run(scene, std::nullopt, 0.3);  // 15 steps, shapes every 10: steps 0, 10 and the final 15
  const RunResult run = run_scene(scene, plan.inputs, plan.duration, dir / "run");
  ASSERT_TRUE(run.finished()) << run.error;
  const VtkExport result = export_run_vtk(dir / "run", dir / "vtk");
  EXPECT_EQ(result.frames, 3u);
  XMLDocument doc;
  const XMLElement* piece = piece_of(doc, dir / "vtk" / "shapes" / "shape_000015.vtp");
  ASSERT_NE(piece, nullptr);
  const std::vector<double> points = numbers(piece->FirstChildElement("Points")->FirstChildElement("DataArray"));
  ASSERT_EQ(points.size(), static_cast<std::size_t>(3 * piece->IntAttribute("NumberOfPoints")));
  // shapes.csv keeps 9 significant digits.
  EXPECT_NEAR(points[points.size() - 3], run.tip_position.x(), 1e-9);
  EXPECT_NEAR(points[points.size() - 2], run.tip_position.y(), 1e-9);
}

TEST(VtkExport, NodesOutOfOrderAreAnErrorNamingTheLine) {
  const auto dir = test::fresh_dir("");
  test::write_file(dir / "shapes.csv", "step,t,node,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,0,0,1\n0,0,2,1,0,0,0,0,0,1\n");
  try {
    export_run_vtk(dir, dir / "vtk");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.key().find("line 3"), std::string::npos) << e.what();
  }
  test::write_file(dir / "shapes.csv", "step,t,x,y,z\n0,0,0,0,0\n");
  EXPECT_THROW(export_run_vtk(dir, dir / "vtk"), InputError);
}

}  // namespace
}  // namespace mcrsim
