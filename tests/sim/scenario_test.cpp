// Scenario files: defaults from the paper, overrides, and bad input named by file and key.
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "sim/coupled/simulation.hpp"
#include "sim/dem/contact_traversal.hpp"
#include "sim/dem/dem_factory.hpp"
#include "sim/gas/vans_gas.hpp"
#include "sim/scene/scenario.hpp"
#include "sim/scene/simulation_builder.hpp"
#include "tests/support/test_support.hpp"

namespace gd::sim {
namespace {

// The error a scenario text raises ("" if it parses).
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_scenario(text, "s.toml", sets);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsAreThePapersSimulation) {
  const Scenario sc = parse_scenario("", "empty.toml");
  ASSERT_EQ(sc.types.size(), 2u);
  EXPECT_EQ(sc.types[0].name, "bulk");
  EXPECT_DOUBLE_EQ(sc.types[0].diameter, 1.7e-3);
  EXPECT_DOUBLE_EQ(sc.types[0].density, 2500);
  EXPECT_DOUBLE_EQ(sc.types[0].youngs_modulus, 5e6);
  EXPECT_DOUBLE_EQ(sc.types[0].poisson_ratio, 0.2);
  EXPECT_DOUBLE_EQ(sc.types[0].restitution, 0.88);
  EXPECT_DOUBLE_EQ(sc.types[0].friction, 0.47);
  EXPECT_EQ(sc.types[1].name, "droplet");
  EXPECT_DOUBLE_EQ(sc.types[1].diameter, 1.1e-3);
  EXPECT_DOUBLE_EQ(sc.types[1].density, 6000);
  EXPECT_DOUBLE_EQ(sc.types[1].poisson_ratio, 0.3);
  EXPECT_DOUBLE_EQ(sc.types[1].restitution, 0.7);
  EXPECT_DOUBLE_EQ(sc.types[1].friction, 0.38);
  EXPECT_DOUBLE_EQ(sc.box.width, 0.400);
  EXPECT_DOUBLE_EQ(sc.box.height, 0.600);
  EXPECT_DOUBLE_EQ(sc.box.thickness, 0.010);
  EXPECT_DOUBLE_EQ(sc.packing.height, 0.480);
  EXPECT_DOUBLE_EQ(sc.droplet.size, 0.050);
  EXPECT_DOUBLE_EQ(sc.droplet.depth, 0.050);  // bottom edge 50 mm below the surface
  EXPECT_DOUBLE_EQ(sc.droplet.center_x, 0.200);
  EXPECT_DOUBLE_EQ(sc.vibration.amplitude, 1e-3);
  EXPECT_DOUBLE_EQ(sc.vibration.frequency, 10);
  EXPECT_DOUBLE_EQ(sc.dt, 1e-5);
  EXPECT_EQ(sc.wall_type, 0);  // walls have the bulk's properties
  const Materials m = sc.materials();
  // Mixing rule: an unlike pair takes the lower e and μ.
  EXPECT_DOUBLE_EQ(m.pair(0, 1).restitution, 0.7);
  EXPECT_DOUBLE_EQ(m.pair(1, 0).mu, 0.38);
}

TEST(Scenario, PairOverridesAndMeanMixing) {
  const Scenario sc = parse_scenario(
      "[contact]\nmixing = \"mean\"\n[contact.pair.bulk.droplet]\nfriction = 0.2\n", "s.toml");
  const Materials m = sc.materials();
  EXPECT_DOUBLE_EQ(m.pair(0, 1).restitution, 0.5 * (0.88 + 0.7));
  EXPECT_DOUBLE_EQ(m.pair(1, 0).mu, 0.2);
  EXPECT_DOUBLE_EQ(m.pair(0, 0).mu, 0.47);
}

TEST(Scenario, OverridesFromTheCommandLine) {
  const Scenario sc = parse_scenario("[run]\nduration = 1.0\n", "s.toml",
                                     {"run.duration=0.25", "types.bulk.friction=0.3",
                                      "packing.method=lattice", "droplet.enabled=false"});
  EXPECT_DOUBLE_EQ(sc.duration, 0.25);
  EXPECT_EQ(sc.steps, 25000);
  EXPECT_DOUBLE_EQ(sc.types[0].friction, 0.3);
  EXPECT_EQ(sc.packing.method, PackingMethod::Lattice);
  // Outputs store the file's text and the overrides beside it.
  EXPECT_EQ(sc.text, "[run]\nduration = 1.0\n");
  EXPECT_EQ(split_overrides(sc.overrides_text()), sc.overrides);
  EXPECT_EQ(sc.overrides.front(), "run.duration=0.25");
  EXPECT_NE(error_of("", {"run.durration=1"}).find("s.toml: run.durration: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("", {"nonsense"}).find("expected key=value"), std::string::npos);
}

TEST(Scenario, DeclaringOneTypeKeepsTheOther) {
  // Changing one property of the bulk must not drop TABLE I's droplet type.
  const Scenario sc = parse_scenario("", "s.toml", {"types.bulk.friction=0"});
  ASSERT_EQ(sc.types.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.types[0].friction, 0);
  EXPECT_EQ(sc.types[1].name, "droplet");
  EXPECT_DOUBLE_EQ(sc.types[1].density, 6000);
  EXPECT_EQ(sc.types[static_cast<std::size_t>(sc.droplet.type)].name, "droplet");
  // A new type is added; the bulk, the walls and the droplet stay what their names say.
  const Scenario more = parse_scenario(
      "[types.sand]\ndiameter = 2e-3\ndensity = 2600\nyoungs_modulus = 5e6\npoisson_ratio = 0.2\n"
      "restitution = 0.8\nfriction = 0.5\n",
      "s.toml");
  ASSERT_EQ(more.types.size(), 3u);
  EXPECT_EQ(more.types[static_cast<std::size_t>(more.packing.bulk_type)].name, "bulk");
  EXPECT_EQ(more.types[static_cast<std::size_t>(more.wall_type)].name, "bulk");
  EXPECT_EQ(more.types[static_cast<std::size_t>(more.droplet.type)].name, "droplet");
  // A new type gives its properties; the first missing one is named, not reported as "<= 0".
  EXPECT_NE(error_of("[types.sand]\ndensity = 2600\n").find("s.toml: types.sand.diameter: missing"),
            std::string::npos);
  const std::string partial =
      error_of("[types.sand]\ndiameter = 2e-3\ndensity = 2600\nyoungs_modulus = 5e6\n");
  EXPECT_NE(partial.find("s.toml: types.sand.poisson_ratio: missing"), std::string::npos)
      << partial;
  EXPECT_EQ(partial.find("must be"), std::string::npos) << partial;
}

TEST(Scenario, UnknownKeyIsNamedWithASuggestion) {
  const std::string e = error_of("[types.bulk]\ndiamter = 0.0017\n");
  EXPECT_NE(e.find("s.toml: types.bulk.diamter: unknown key (did you mean 'diameter'?)"),
            std::string::npos)
      << e;
  EXPECT_NE(error_of("[vibraton]\namplitude = 0.001\n").find("s.toml: vibraton: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("[[particles]]\ntype = \"bulk\"\nposition = [0.01, 0.01, 0.005]\n"
                     "colour = 1\n[packing]\nmethod = \"particles\"\n")
                .find("particles[0].colour: unknown key"),
            std::string::npos);
}

TEST(Scenario, NegativeRadiusIsRejected) {
  EXPECT_NE(error_of("[types.bulk]\ndiameter = -0.0017\n")
                .find("s.toml: types.bulk.diameter: must be > 0"),
            std::string::npos);
  EXPECT_NE(error_of("[packing]\nmethod = \"particles\"\n[[particles]]\ntype = \"bulk\"\n"
                     "diameter = -1e-3\nposition = [0.01, 0.01, 0.005]\n")
                .find("s.toml: particles[0].diameter: must be > 0"),
            std::string::npos);
}

TEST(Scenario, DropletOutsideTheBedIsRejected) {
  EXPECT_NE(
      error_of("[droplet]\ndepth = 0.6\n").find("s.toml: droplet.depth: droplet outside the bed"),
      std::string::npos);
  EXPECT_NE(error_of("[droplet]\ncenter_x = 0.39\n")
                .find("s.toml: droplet.center_x: droplet outside the bed"),
            std::string::npos);
  EXPECT_NE(error_of("[droplet]\ndepth = 0.01\nsize = 0.05\n")
                .find("s.toml: droplet.size: droplet outside the bed"),
            std::string::npos);
}

TEST(Scenario, TimeStepAboveTheRayleighBoundIsRejected) {
  const std::string e = error_of("[run]\ndt = 1e-4\n");
  EXPECT_NE(e.find("s.toml: run.dt: "), std::string::npos) << e;
  EXPECT_NE(e.find("Rayleigh time"), std::string::npos) << e;
  EXPECT_EQ(error_of("[run]\ndt = 2e-5\n"), "");  // 0.2 x 1.02e-4 s
  // Only the types the run's particles have limit dt: a bed of big stiff-enough spheres alone.
  const std::string big =
      "[run]\ndt = 4e-5\n[types.big]\ndiameter = 8e-3\ndensity = 2500\nyoungs_modulus = 5e6\n"
      "poisson_ratio = 0.2\nrestitution = 0.9\nfriction = 0.5\n[droplet]\nenabled = false\n"
      "[packing]\nbulk_type = \"big\"\n";
  EXPECT_EQ(error_of(big), "");
  EXPECT_NE(error_of(big + "[contact]\nrayleigh_fraction = 0.05\n").find("type 'big'"),
            std::string::npos);
}

TEST(Scenario, OverlappingInitialParticlesAreRejected) {
  const std::string base =
      "[box]\nwidth = 0.02\nheight = 0.02\nthickness = 0.006\n[packing]\nmethod = \"particles\"\n"
      "[[particles]]\ntype = \"bulk\"\nposition = [0.005, 0.005, 0.003]\n"
      "[[particles]]\ntype = \"bulk\"\nposition = [0.0067, 0.005, 0.003]\n";
  EXPECT_EQ(error_of(base), "");  // exactly touching
  const std::string over =
      base + "[[particles]]\ntype = \"droplet\"\nposition = [0.0060, 0.0062, 0.003]\n";
  const std::string e = error_of(over);
  EXPECT_NE(e.find("s.toml: particles[2]: overlaps particles["), std::string::npos) << e;
}

TEST(Scenario, TypeAndSyntaxErrorsNameTheKeyOrLine) {
  EXPECT_NE(
      error_of("[run]\ndt = \"fast\"\n").find("s.toml: run.dt: expected a number, got a string"),
      std::string::npos);
  EXPECT_NE(error_of("[run\ndt = 1\n").find("s.toml:1:"), std::string::npos);
  EXPECT_NE(error_of("[packing]\nmethod = \"heap\"\n").find("s.toml: packing.method:"),
            std::string::npos);
  EXPECT_NE(error_of("[droplet]\ntype = \"sand\"\n")
                .find("s.toml: droplet.type: no particle type 'sand'"),
            std::string::npos);
  EXPECT_NE(error_of("[gas]\nmodel = \"lbm\"\n").find("s.toml: gas.model:"), std::string::npos);
  EXPECT_NE(error_of("[packing]\nheight = 0.7\n").find("s.toml: packing.height:"),
            std::string::npos);
}

// A value where a table of settings belongs is named as such, in the file or from --set, for
// every table (no "did you mean 'run'?" when the user wrote run).
TEST(Scenario, AValueWhereATableBelongsIsNamedAsSuch) {
  for (const char* table : {"run", "box", "gas", "output", "vibration", "packing", "droplet"}) {
    SCOPED_TRACE(table);
    const std::string from_file = error_of(std::string(table) + " = 3\n");
    EXPECT_NE(from_file.find(std::string(table) + ": is a table of settings"), std::string::npos)
        << from_file;
    EXPECT_EQ(from_file.find("did you mean"), std::string::npos) << from_file;
    const std::string from_set = error_of("", {std::string(table) + "=3"});
    EXPECT_NE(from_set.find("is a table of settings"), std::string::npos) << from_set;
    EXPECT_EQ(from_set.find("did you mean"), std::string::npos) << from_set;
  }
  // Inside a table present in the file, --set names one of its keys as the way to go.
  const std::string e = error_of("[run]\nduration = 0.5\n", {"run=3"});
  EXPECT_NE(e.find("--set run.duration="), std::string::npos) << e;
  // A misspelt scalar still gets its suggestion.
  EXPECT_NE(error_of("[run]\nduraton = 1\n").find("did you mean 'duration'"), std::string::npos);
}

// Issue 9, defect 7: no key takes a non-finite or overflowing value, in the file or from --set;
// the errors name file and key and print readable numbers.
TEST(Scenario, NonFiniteAndOverflowingValuesAreRejected) {
  struct Case {
    std::string text, key;
  };
  const std::vector<Case> cases = {
      {"[run]\nduration = inf\n", "run.duration"},
      {"[run]\nduration = nan\n", "run.duration"},
      {"[run]\nduration = 1e30\n", "run.duration"},
      {"[run]\nduration = 1e9\n", "run.duration"},  // finite, but 1e14 steps
      {"[run]\ndt = 1e-320\n", "run.dt"},
      {"[run]\ndt = -inf\n", "run.dt"},
      {"[output]\nsnapshot_interval = inf\n", "output.snapshot_interval"},
      {"[output]\ncheckpoint_interval = inf\n", "output.checkpoint_interval"},
      {"[output]\ncheckpoint_interval = 1e20\n", "output.checkpoint_interval"},
      {"[vibration]\namplitude = inf\n", "vibration.amplitude"},
      {"[vibration]\namplitude = 1e30\n", "vibration.amplitude"},
      {"[vibration]\namplitude = 5\n", "vibration.amplitude"},  // more than the box height
      {"[vibration]\nfrequency = 1e6\n", "vibration.frequency"},
      {"[gravity]\ng = inf\n", "gravity.g"},
      {"[box]\nwidth = inf\n", "box.width"},
      {"[types.bulk]\ndensity = nan\n", "types.bulk.density"},
      {"[types.bulk]\nyoungs_modulus = 1e300\n", "types.bulk.youngs_modulus"},
      {"[contact]\nskin = inf\n", "contact.skin"},
      {"[packing]\nsettle_speed = inf\n", "packing.settle_speed"},
      {"[droplet]\ncenter_x = -inf\n", "droplet.center_x"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find("s.toml: " + c.key + ": "), std::string::npos) << c.text << " -> " << e;
    EXPECT_LT(e.size(), 300u) << e;  // no 309-digit numbers
  }
  for (const char* set : {"run.duration=inf", "run.duration=1e30", "run.dt=1e-320",
                          "vibration.amplitude=inf", "output.snapshot_interval=nan"}) {
    const std::string e = error_of("", {set});
    const std::string key = std::string(set).substr(0, std::string(set).find('='));
    EXPECT_NE(e.find("s.toml: " + key + ": "), std::string::npos) << set << " -> " << e;
  }
  EXPECT_NE(error_of("[run]\nduration = inf\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of("[run]\nduration = 1e30\n").find("1e+30"), std::string::npos);
  // The range still admits every real run: 20 s of the paper's bed, a 1 µs step, 100 Hz.
  EXPECT_EQ(error_of("[run]\nduration = 20\ndt = 1e-6\n[vibration]\nfrequency = 100\n"), "");
  const Scenario sc = parse_scenario("[run]\nduration = 1000\ndt = 1e-6\n", "s.toml");
  EXPECT_EQ(sc.steps, 1000000000L);
}

TEST(Scenario, AMissingPackingFileIsNamedByLoad) {
  gd::test::TempDir tmp;
  std::ofstream(tmp / "s.toml") << "[packing]\nmethod = \"file\"\nfile = \"nowhere.h5\"\n"
                                   "[droplet]\nenabled = false\n";
  try {
    load_scenario(tmp / "s.toml");
    FAIL() << "a missing packing file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(
        std::string(e.what()).find((tmp / "s.toml").string() + ": packing.file: no such file"),
        std::string::npos)
        << e.what();
  }
}

TEST(Scenario, PresetsParse) {
  for (const char* p : {"paper_bed.toml", "small_bed.toml"}) {
    const auto path = gd::test::source_dir() / "sim" / "scene" / "presets" / p;
    EXPECT_NO_THROW(load_scenario(path)) << p;
  }
  const Scenario sc = load_scenario(gd::test::source_dir() / "sim/scene/presets/paper_bed.toml");
  EXPECT_NEAR(sc.vibration.gamma(sc.g), 0.40, 0.01);
}

// The contact law and the neighbour search are chosen by name through the DEM factories
// (sim/dem/dem_factory.hpp); the defaults are the implementations in use, and an unknown name is
// an error naming the key and the known names.
TEST(Scenario, ModulesAreChosenByNameThroughTheFactories) {
  const gd::sim::Scenario sc = gd::sim::parse_scenario("", "s.toml");
  EXPECT_EQ(sc.dem_settings().contact_model, "hertz_mindlin");
  EXPECT_EQ(sc.dem_settings().neighbor_search, "cell_verlet");
  EXPECT_NE(gd::sim::make_contact_model(sc.dem_settings()), nullptr);
  EXPECT_NE(gd::sim::make_neighbor_search(sc.dem_settings()), nullptr);
  const std::string c = error_of("[contact]\nmodel = \"walton_braun\"\n");
  EXPECT_NE(c.find("s.toml: contact.model: unknown contact law \"walton_braun\" (known: "
                   "\"hertz_mindlin\", \"hertz\", \"hooke\")"),
            std::string::npos)
      << c;
  const std::string n = error_of("[neighbor]\nsearch = \"brute\"\n");
  EXPECT_NE(n.find("s.toml: neighbor.search: unknown neighbour search \"brute\""),
            std::string::npos)
      << n;
  gd::sim::DemSettings d;
  d.contact_model = "walton_braun";
  EXPECT_THROW(gd::sim::make_contact_model(d), gd::Error);
  // The search is the factory's on any communicator too (Simulation::set_communicator asks it
  // again), so a name it does not know never runs as the default.
  gd::sim::DemSettings s;
  s.neighbor_search = "brute";
  EXPECT_THROW(gd::sim::make_neighbor_search(s, gd::sim::Communicator{}), gd::Error);
  EXPECT_THROW(gd::sim::Simulation(gd::sim::System{}, gd::sim::Materials{}, gd::sim::WallSet{}, s),
               gd::Error);
}

// The second law and the second tangential model are picked by name, with the settings only
// they use refused elsewhere (issue 22 item 1).
TEST(Scenario, HookeAndNoHistoryAreChosenWithTheirOwnSettings) {
  const gd::sim::Scenario h = gd::sim::parse_scenario(
      "[contact]\nmodel = \"hooke\"\ncharacteristic_velocity = 0.5\ntangential = \"no_history\"\n"
      "tangential_damping = false\n",
      "s.toml");
  const gd::sim::DemSettings d = h.dem_settings();
  EXPECT_EQ(d.contact_model, "hooke");
  EXPECT_EQ(d.tangential_model, "no_history");
  EXPECT_EQ(d.law.characteristic_velocity, 0.5);
  EXPECT_FALSE(d.law.tangential_damping);
  EXPECT_NE(gd::sim::make_contact_model(d), nullptr);
  const auto fails = [](const std::string& toml, const std::string& message) {
    const std::string e = error_of(toml);
    EXPECT_NE(e.find(message), std::string::npos) << toml << " gave: " << e;
  };
  fails("[contact]\nmodel = \"hooke\"\n",
        "s.toml: contact.characteristic_velocity: contact.model = \"hooke\" needs it");
  fails("[contact]\nmodel = \"hooke\"\ncharacteristic_velocity = -1\n",
        "s.toml: contact.characteristic_velocity: must be > 0");
  fails("[contact]\ncharacteristic_velocity = 1\n",
        "s.toml: contact.characteristic_velocity: only contact.model = \"hooke\" uses it");
  fails("[contact]\ntangential_damping = false\n",
        "s.toml: contact.tangential_damping: only contact.model = \"hooke\"");
  fails("[contact]\ntangential = \"no_history\"\n",
        "s.toml: contact.tangential: \"hertz_mindlin\" has tangential history");
  fails("[contact]\nmodel = \"hertz\"\ntangential = \"rolling\"\n",
        "s.toml: contact.tangential: unknown tangential model \"rolling\" (known: \"history\", "
        "\"no_history\")");
  gd::sim::DemSettings no_v;
  no_v.contact_model = "hooke";
  EXPECT_THROW(gd::sim::make_contact_model(no_v), gd::Error);
}

}  // namespace
}  // namespace gd::sim

namespace gd::sim {
namespace {

// The one builder (shape issue item 2) takes every module the scenario names: the contact law,
// the gas with its drag law and void fraction, and walls given instead of the box.
TEST(SimulationBuilder, TakesTheModulesTheScenarioNames) {
  const Scenario sc = parse_scenario(
      "[box]\nwidth = 0.02\nheight = 0.04\nthickness = 0.01\n[packing]\nheight = "
      "0.02\n[droplet]\nenabled = false\n"
      "[contact]\nmodel = \"hooke\"\ncharacteristic_velocity = 0.2\ntangential = \"no_history\"\n"
      "[gas]\nmodel = \"vans\"\nU = 0.5\ncell_size = 0.005\ndrag = \"schiller_naumann\"\n"
      "void_fraction = \"centre\"\n",
      "s.toml");
  System s;
  s.add({0.01, 0.005, 0.005}, 0.85e-3, 2500, 0);
  const Simulation sim = build_simulation(sc, s);
  EXPECT_NE(dynamic_cast<const HookeNoHistory*>(&sim.contact_model()), nullptr);
  const auto* gas = dynamic_cast<const VansGas*>(&sim.gas());
  ASSERT_NE(gas, nullptr);
  EXPECT_EQ(gas->drag_law().name(), "schiller_naumann");
  EXPECT_EQ(gas->void_fraction_model().name(), "centre");
  EXPECT_EQ(sim.walls().size(), sc.walls().size());
  WallSet floor_only;
  floor_only.add({{0, 1, 0}, 0.0, "floor"});
  const Simulation open = build_simulation(sc, s, {}, {floor_only, {}});
  EXPECT_EQ(open.walls().size(), 1u);
  EXPECT_NE(dynamic_cast<const HertzMindlinHistory*>(
                &build_simulation(parse_scenario("", "t.toml"), s).contact_model()),
            nullptr);
}

}  // namespace
}  // namespace gd::sim
