// The preview command: a walk (and another beside it) as one HTML page (tools/preview.hpp).
#include "cli.hpp"
#include "preview.hpp"

namespace anyrig::cli {

std::vector<Command> add_preview_command(CLI::App& app, Globals&) {
  struct State {
    std::string walk, compare, out;
  };
  auto s = std::make_shared<State>();
  auto* p = app.add_subcommand("preview", "write a web page that plays a walk (BVH or glTF), no network needed");
  p->add_option("walk", s->walk, "the walk: .bvh, .glb or .gltf")->required();
  p->add_option("--compare", s->compare, "another walk (BVH or glTF) to play beside it");
  p->add_option("-o,--out", s->out, "HTML file to write")->required();
  return {{p, [s] {
             write_preview(s->out, s->walk, s->compare);
             std::printf("wrote %s: open it in a web browser\n", s->out.c_str());
             return 0;
           }}};
}

}  // namespace anyrig::cli
