// imdial synth: a synthetic tabletop scene with exact answers (PCD + PNG + truth.json).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "imdial/formats/json.h"
#include "imdial/formats/text.h"
#include "imdial/grasp/synth.h"

namespace imdial::tools {

int run_synth(int argc, char** argv) {
  std::string preset = "clutter";  // the command's defaults: no options struct holds these two
  double mesh_size = 0.12;
  std::vector<std::string> meshes;
  std::filesystem::path out;
  grasp::SynthCamera camera;  // --distance, --elevation
  grasp::SynthNoise noise;    // --noise, --dropout, --holes, --seed
  bool exact = false;
  CommandApp app("synth",
                 "Render a synthetic tabletop scene (D435 intrinsics, noise ~ distance^2, holes) and write "
                 "DIR/scene.pcd, color.png, depth.png and truth.json (exact object centres and boxes).");
  app.add_option("-o,--output", out, "output folder")->required();
  app.add_option("--preset", preset, choices_help("single, clutter (default), stacked or round", preset));
  app.add_option("--mesh", meshes, "mesh files (OBJ, PLY, STL, GLB, ... via assimp) placed in a row instead of a preset");
  add_option_with_default(app, "--mesh-size", mesh_size, "largest extent of each --mesh, m (default {})");
  add_option_with_default(app, "--distance", camera.distance, "camera to table centre, m (default {})");
  add_option_with_default(app, "--elevation", camera.elevation_deg, "camera elevation above the table, degrees (default {})");
  add_option_with_default(app, "--noise", noise.axial, "axial sigma = NOISE * z^2 (default {})");
  add_option_with_default(app, "--dropout", noise.dropout, "share of isolated invalid pixels (default {})");
  add_option_with_default(app, "--holes", noise.hole_patches, "random rectangular holes (default {})");
  add_option_with_default(app, "--seed", noise.seed, "random seed (default {})");
  app.add_flag("--exact", exact, "no noise, no holes");
  app.add_format_option();
  if (int rc = parse(app, argc, argv); rc >= 0) return rc;
  grasp::SynthScene scene;
  if (meshes.empty()) {
    auto s = grasp::preset_scene(preset);
    if (!s) return report_error(make_error(s.error().message, "--preset"));
    scene = std::move(*s);
  } else {
    double x = -(static_cast<double>(meshes.size()) - 1) / 2 * (mesh_size + 0.03);
    for (const auto& m : meshes) {
      auto mesh = grasp::load_mesh(m);
      if (!mesh) return report_error(mesh.error());
      grasp::normalize_mesh(*mesh, mesh_size);
      grasp::SceneObject o;
      o.name = std::filesystem::path(m).stem().string();
      o.mesh = std::move(*mesh);
      o.position = {x, 0};
      x += mesh_size + 0.03;
      scene.objects.push_back(std::move(o));
    }
  }
  scene.camera.distance = camera.distance;
  scene.camera.elevation_deg = camera.elevation_deg;
  scene.noise.axial = noise.axial;
  scene.noise.dropout = noise.dropout;
  scene.noise.hole_patches = noise.hole_patches;
  scene.noise.seed = noise.seed;
  scene.noise.enabled = !exact;
  const auto rendered = grasp::render_scene(scene);
  if (auto s = grasp::write_scene(rendered, scene.camera, out); !s) return report_error(s.error());
  if (app.format() == OutputFormat::kJson) {
    JsonWriter w;
    w.begin_object().key("output").value(out.string()).key("files").begin_array();
    for (const char* f : {"scene.pcd", "color.png", "depth.png", "truth.json"}) w.value(f);
    w.end_array().key("objects").begin_array();
    for (const auto& o : rendered.objects) {
      w.begin_object().key("name").value(o.name).key("label").value(static_cast<std::int64_t>(o.label)).key("box").value(o.box);
      w.key("centre").begin_array().value(o.centre.x()).value(o.centre.y()).value(o.centre.z()).end_array().end_object();
    }
    w.end_array().end_object();
    std::cout << w.str() << '\n';
    return 0;
  }
  std::cout << "wrote " << (out / "scene.pcd").string() << ", color.png, depth.png, truth.json ("
            << plural(rendered.objects.size(), "object") << ")\n";
  for (const auto& o : rendered.objects)
    std::cout << "  " << o.name << " label " << o.label << " box " << to_string(o.box) << " centre " << o.centre.transpose() << "\n";
  return 0;
}

}  // namespace imdial::tools
