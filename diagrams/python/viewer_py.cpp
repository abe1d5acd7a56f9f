/// The browser viewer from a script (a build with the viewer, DAC_WITH_VIEWER): a Viewer serves
/// the live view (port >= 0) and records the replay page of any diagram it is attached to, as
/// dac_lwr_phantom --viewer does (experiments::ViewerAttachment, visualization::AddVisualizer):
///
///   viewer = dac.Viewer(urdf, port=0)                 # prints the URL when port >= 0
///   viewer.Attach(builder, scene, model)              # the scene's outputs, found by name
///   ... build, simulate ...
///   viewer.Finish(out, "name", "title")               # DIR/name.html; returns its path

#include <filesystem>
#include <string>

#include "dac/diagrams/experiments/viewer_attachment.h"
#include "dac/systems/framework/diagram_builder.h"
#include "dac/systems/visualization/add_visualizer.h"
#include "internal/bindings.h"

namespace dac::python {

void BindViewer(py::module_& m) {
  using experiments::ViewerAttachment;
  using experiments::ViewerAttachmentOptions;
  using visualization::VisualizerSources;
  py::class_<ViewerAttachment>(m, "Viewer",
                               "The browser viewer of a diagram: the live view (port >= 0; 0 a "
                               "free port) and the replay page (viewer_attachment.h).")
      .def(py::init([](const std::string& urdf, int port, const std::string& host,
                       double wait_for_client_s, double keep_s, double publish_period,
                       const Eigen::Vector3d& surface_normal) {
             return std::make_unique<ViewerAttachment>(
                 urdf, ViewerAttachmentOptions{.port = port,
                                               .host = host,
                                               .wait_for_client_s = wait_for_client_s,
                                               .keep_s = keep_s,
                                               .publish_period = publish_period,
                                               .surface_normal = surface_normal});
           }),
           py::arg("urdf") = "", py::arg("port") = -1, py::arg("host") = "127.0.0.1",
           py::arg("wait_for_client_s") = 0.0, py::arg("keep_s") = 0.0,
           py::arg("publish_period") = 1.0 / 30.0,
           py::arg("surface_normal") = Eigen::Vector3d::Zero())
      .def(
          "Attach",
          [](ViewerAttachment& v, systems::DiagramBuilder& builder, const systems::System& scene,
             const multibody::RobotModel& model) {
            v.Attach(builder, VisualizerSources::Of(scene), model);
          },
          py::arg("builder"), py::arg("scene"), py::arg("model"),
          "Adds the Visualizer on the outputs of `scene` (a system already in `builder`: "
          "robot_state, tool_position, field, engaged, level_set; user_force and true_field "
          "when it has them) and starts the feed.")
      .def(
          "AttachToExported",
          [](ViewerAttachment& v, systems::DiagramBuilder& builder,
             const multibody::RobotModel& model) {
            v.Attach(builder, VisualizerSources::ExportedBy(builder), model);
          },
          py::arg("builder"), py::arg("model"),
          "The same on the outputs `builder` has exported under those names.")
      .def(
          "Finish",
          [](ViewerAttachment& v, const std::string& out, const std::string& name,
             const std::string& title) {
            py::gil_scoped_release release;  // --viewer-keep: serves for a while
            return v.Finish(out, name, title).string();
          },
          py::arg("out"), py::arg("name"), py::arg("title") = "",
          "Stops the feed (every frame published), serves keep_s more, writes out/name.html; "
          "returns its path.")
      .def(
          "url",
          [](const ViewerAttachment& v) {
            return v.server() != nullptr ? v.server()->url() : std::string();
          },
          "The live view's address (with its token beyond loopback), or '' without one.")
      .def("num_frames", [](const ViewerAttachment& v) { return v.recorder().num_frames(); });
}

}  // namespace dac::python
