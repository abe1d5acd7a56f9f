#include "dac/systems/multibody/urdf_perturbation.h"

#include <tinyxml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <Eigen/Core>

#include "dac/systems/multibody/internal/urdf_spec.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::multibody {

namespace {

constexpr const char* kSource = "PerturbUrdfInertials";

// splitmix64 (Steele, Lea & Flood): a stream per (seed, link) of uniforms in [0, 1).
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class Stream {
 public:
  Stream(std::uint64_t seed, std::uint64_t link) : state_(Mix(seed) ^ Mix(link + 1)) {}
  double Uniform() {
    state_ += 0x9E3779B97F4A7C15ull;
    return static_cast<double>(Mix(state_) >> 11) * 0x1.0p-53;
  }
  double Symmetric() { return 2.0 * Uniform() - 1.0; }  // [−1, 1)
  double Normal() {                                     // Box–Muller
    const double u1 = 1.0 - Uniform();                  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
};

std::string Format(double x) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x);
  return std::string(buffer.data(), result.ptr);
}

[[noreturn]] void Fail(const std::string& link, const std::string& what) {
  throw UrdfError(std::string(kSource) + ": link '" + link + "': " + what);
}

double ParseNumber(const char* text, const std::string& link, const std::string& what) {
  if (text == nullptr) Fail(link, what + " is missing");
  std::string s(text);
  const auto first = s.find_first_not_of(" \t\r\n");
  const auto last = s.find_last_not_of(" \t\r\n");
  if (first == std::string::npos) Fail(link, what + " is empty");
  s = s.substr(first, last - first + 1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || end != s.data() + s.size()) {
    Fail(link, what + " '" + s + "' is not a number");
  }
  return value;
}

Eigen::Vector3d ParseTriple(const char* text, const std::string& link, const std::string& what) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (text == nullptr) return v;  // URDF's default: zero
  std::istringstream in{std::string(text)};
  std::string word;
  int k = 0;
  while (in >> word) {
    if (k == 3) Fail(link, what + " '" + text + "' has more than 3 numbers");
    v[k++] = ParseNumber(word.c_str(), link, what);
  }
  if (k != 3) Fail(link, what + " '" + text + "' needs 3 numbers");
  return v;
}

void CheckPercent(double value, const char* field) {
  if (!(std::isfinite(value) && value >= 0.0 && value < 100.0)) {
    throw std::invalid_argument(std::string(kSource) + ": " + field + " = " + Format(value) +
                                " must be in [0, 100)");
  }
}

}  // namespace

std::string PerturbUrdfInertials(const std::string& urdf_xml,
                                 const InertialPerturbation& perturbation, std::uint64_t seed) {
  CheckPercent(perturbation.mass_percent, "mass_percent");
  CheckPercent(perturbation.inertia_percent, "inertia_percent");
  if (!(std::isfinite(perturbation.com_offset_m) && perturbation.com_offset_m >= 0.0)) {
    throw std::invalid_argument(std::string(kSource) + ": com_offset_m = " +
                                Format(perturbation.com_offset_m) + " must be finite and >= 0");
  }
  // The input must be a URDF that loads (urdfdom's checks and dac's, with their messages).
  internal::ParseUrdf(urdf_xml, "<string>");

  TiXmlDocument document;
  document.Parse(urdf_xml.c_str());
  if (document.Error()) {
    throw UrdfError(std::string(kSource) + ": line " + std::to_string(document.ErrorRow()) + ": " +
                    document.ErrorDesc());
  }
  TiXmlElement* robot = document.FirstChildElement("robot");
  if (robot == nullptr) throw UrdfError(std::string(kSource) + ": no <robot> element");

  std::uint64_t link_index = 0;
  for (TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link"), ++link_index) {
    const char* name_attribute = link->Attribute("name");
    const std::string name = name_attribute != nullptr ? name_attribute : "";
    // Every draw of the link, whatever the percentages: the stream does not depend on them.
    Stream stream(seed, link_index);
    const double u_mass = stream.Symmetric();
    const double u_inertia = stream.Symmetric();
    Eigen::Vector3d direction(stream.Normal(), stream.Normal(), stream.Normal());
    const double radius = perturbation.com_offset_m * std::cbrt(stream.Uniform());
    direction = direction.norm() > 0.0 ? Eigen::Vector3d(direction.normalized())
                                       : Eigen::Vector3d(Eigen::Vector3d::UnitX());

    TiXmlElement* inertial = link->FirstChildElement("inertial");
    if (inertial == nullptr) continue;  // a massless frame stays massless

    TiXmlElement* mass = inertial->FirstChildElement("mass");
    if (mass == nullptr) Fail(name, "<inertial> has no <mass>");
    const double m = ParseNumber(mass->Attribute("value"), name, "<mass value>");
    mass->SetAttribute("value", Format(m * (1.0 + u_mass * perturbation.mass_percent / 100.0)));

    TiXmlElement* origin = inertial->FirstChildElement("origin");
    if (origin == nullptr) {
      TiXmlElement added("origin");
      added.SetAttribute("rpy", "0 0 0");
      origin = inertial->InsertBeforeChild(inertial->FirstChild(), added)->ToElement();
    }
    const Eigen::Vector3d c =
        ParseTriple(origin->Attribute("xyz"), name, "<inertial><origin xyz>") + radius * direction;
    origin->SetAttribute("xyz", Format(c.x()) + " " + Format(c.y()) + " " + Format(c.z()));

    TiXmlElement* inertia = inertial->FirstChildElement("inertia");
    if (inertia == nullptr) Fail(name, "<inertial> has no <inertia>");
    const double factor = 1.0 + u_inertia * perturbation.inertia_percent / 100.0;
    for (const char* entry : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
      const double value =
          ParseNumber(inertia->Attribute(entry), name, std::string("<inertia ") + entry + ">");
      inertia->SetAttribute(entry, Format(value * factor));
    }
  }

  TiXmlPrinter printer;
  printer.SetIndent("  ");
  document.Accept(&printer);
  std::string perturbed = printer.Str();
  internal::ParseUrdf(perturbed, "<perturbed URDF>");  // valid by construction; checked anyway
  return perturbed;
}

}  // namespace dac::multibody
