/// @file
/// @brief ModelConfig JSON parsing with key-path errors, serialisation and validation.
#include "gears/nn/config.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "gears/core/error.hpp"

namespace gears {
namespace {

using nlohmann::json;

/// Reads one JSON object, remembers which keys were read and rejects the rest, so a typo in a
/// key is an error rather than a silently ignored setting.
class Reader {
 public:
  Reader(const json& j, std::string path, const std::string& source)
      : m_j(j), m_path(std::move(path)), m_source(source) {
    GEARS_CHECK(m_j.is_object(), m_source, ": '", m_path.empty() ? "<root>" : m_path,
                "' must be a JSON object, got ", m_j.type_name());
  }

  std::string key_path(const std::string& key) const {
    return m_path.empty() ? key : m_path + "." + key;
  }

  const json* find(const std::string& key) {
    m_seen.insert(key);
    auto it = m_j.find(key);
    return it == m_j.end() ? nullptr : &*it;
  }

  void read(const std::string& key, int& v) {
    if (const json* x = find(key)) {
      GEARS_CHECK(x->is_number_integer(), m_source, ": '", key_path(key),
                  "' must be an integer, got ", x->dump());
      v = x->get<int>();
    }
  }
  void read(const std::string& key, std::uint64_t& v) {
    if (const json* x = find(key)) {
      GEARS_CHECK(x->is_number_unsigned() || (x->is_number_integer() && x->get<long long>() >= 0),
                  m_source, ": '", key_path(key), "' must be a non-negative integer, got ",
                  x->dump());
      v = x->get<std::uint64_t>();
    }
  }
  void read(const std::string& key, double& v) {
    if (const json* x = find(key)) {
      GEARS_CHECK(x->is_number(), m_source, ": '", key_path(key), "' must be a number, got ",
                  x->dump());
      v = x->get<double>();
    }
  }
  void read(const std::string& key, bool& v) {
    if (const json* x = find(key)) {
      GEARS_CHECK(x->is_boolean(), m_source, ": '", key_path(key),
                  "' must be a boolean (true/false), got ", x->dump());
      v = x->get<bool>();
    }
  }
  void read(const std::string& key, std::string& v) {
    if (const json* x = find(key)) {
      GEARS_CHECK(x->is_string(), m_source, ": '", key_path(key), "' must be a string, got ",
                  x->dump());
      v = x->get<std::string>();
    }
  }
  void read(const std::string& key, std::vector<int>& v) {
    if (const json* x = find(key)) {
      bool ok = x->is_array();
      if (ok)
        for (const auto& e : *x) ok = ok && e.is_number_integer();
      GEARS_CHECK(ok, m_source, ": '", key_path(key), "' must be an array of integers, got ",
                  x->dump());
      v = x->get<std::vector<int>>();
    }
  }
  void read(const std::string& key, std::array<double, 3>& v) {
    if (const json* x = find(key)) {
      bool ok = x->is_array() && x->size() == 3;
      if (ok)
        for (const auto& e : *x) ok = ok && e.is_number();
      GEARS_CHECK(ok, m_source, ": '", key_path(key), "' must be an array of 3 numbers, got ",
                  x->dump());
      for (int i = 0; i < 3; ++i) v[static_cast<std::size_t>(i)] = (*x)[i].get<double>();
    }
  }

  /// A nested object (absent → an empty object, so every default applies).
  Reader child(const std::string& key) {
    static const json kEmpty = json::object();
    const json* x = find(key);
    return Reader(x ? *x : kEmpty, key_path(key), m_source);
  }

  /// Rejects keys that were never read.
  void finish() const {
    for (auto it = m_j.begin(); it != m_j.end(); ++it)
      GEARS_CHECK(m_seen.count(it.key()) > 0, m_source, ": unknown key '", key_path(it.key()),
                  "' (see docs/CONFIG.md for the keys)");
  }

 private:
  const json& m_j;
  std::string m_path;
  const std::string& m_source;
  std::set<std::string> m_seen;
};

/// Reading through a Reader: each section must hold only known keys.
class ReadVisitor {
 public:
  explicit ReadVisitor(Reader& r) : m_r(r) {}
  template <typename T>
  void field(const std::string& key, T& v) {
    m_r.read(key, v);
  }
  template <typename F>
  void section(const std::string& key, F&& f) {
    Reader child = m_r.child(key);
    ReadVisitor v(child);
    f(v);
    child.finish();
  }

 private:
  Reader& m_r;
};

/// Writing into a JSON object.
class WriteVisitor {
 public:
  explicit WriteVisitor(json& j) : m_j(j) {}
  template <typename T>
  void field(const std::string& key, T& v) {
    m_j[key] = v;
  }
  template <typename F>
  void section(const std::string& key, F&& f) {
    WriteVisitor v(m_j[key]);
    f(v);
  }

 private:
  json& m_j;
};

/// Every key of a configuration file (docs/CONFIG.md), in file order: the one list that both
/// reading and writing follow, so the two cannot drift apart.
template <typename V>
void visit_config(V& root, ModelConfig& c) {
  root.field("name", c.name);
  root.field("device", c.device);
  root.section("sensors", [&](V& s) {
    s.section("cube", [&](V& r) {
      r.field("side", c.cube.side);
      r.field("offset", c.cube.offset);
      r.field("points", c.cube.num_points);
      r.field("surface_samples", c.cube.surface_samples);
    });
    s.section("trajectory", [&](V& r) {
      r.field("samples", c.trajectory.samples);
      r.field("step", c.trajectory.step);
      r.field("fps", c.trajectory.fps);
    });
    s.section("local", [&](V& r) {
      r.field("radius", c.local.radius);
      r.field("max_points", c.local.max_points);
      r.field("surface_samples", c.local.surface_samples);
    });
    s.section("rays", [&](V& r) {
      r.field("directions", c.rays.directions);
      r.field("max_distance", c.rays.max_distance);
    });
  });
  root.section("model", [&](V& m) {
    m.section("joint_init", [&](V& r) {
      r.field("encoder", c.joint_init.encoder_hidden);
      r.field("object_feature", c.joint_init.object_feature);
      r.field("head", c.joint_init.head_hidden);
      r.field("dropout", c.joint_init.dropout);
    });
    m.section("local_net", [&](V& r) {
      r.field("hidden", c.local_net.hidden);
      r.field("out", c.local_net.out);
      r.field("pool", c.local_net.pool);
      r.field("embed_hidden", c.local_net.embed_hidden);
      r.field("embed_out", c.local_net.embed_out);
    });
    m.section("displacement", [&](V& r) {
      r.field("enabled", c.displacement.enabled);
      r.field("mixer", c.displacement.mixer);
      r.field("blocks", c.displacement.blocks);
      r.field("heads", c.displacement.heads);
      r.field("ffn", c.displacement.ffn);
      r.field("dropout", c.displacement.dropout);
      r.field("frame_context", c.displacement.frame_context);
    });
  });
  root.section("train", [&](V& r) {
    r.field("window", c.train.window);
    r.field("stride", c.train.stride);
    r.field("batch", c.train.batch);
    r.field("lr", c.train.lr);
    r.field("lr_min", c.train.lr_min);
    r.field("t0_epochs", c.train.t0_epochs);
    r.field("epochs", c.train.epochs);
    r.field("weight_decay", c.train.weight_decay);
    r.field("init_weight", c.train.init_weight);
    r.field("disp_weight", c.train.disp_weight);
    r.field("disp_loss", c.train.disp_loss);
    r.field("init_noise", c.train.init_noise);
    r.field("init_bend", c.train.init_bend);
    r.field("refine_passes", c.train.refine_passes);
    r.field("seed", c.train.seed);
  });
  root.section("data", [&](V& r) { r.field("use_synthetic", c.data.use_synthetic); });
  root.section("inference",
               [&](V& r) { r.field("refine_iterations", c.inference.refine_iterations); });
}

}  // namespace

ModelConfig model_config_from_json(const json& j, const std::string& source) {
  ModelConfig c;
  Reader root(j, "", source);
  ReadVisitor v(root);
  visit_config(v, c);
  root.finish();
  validate(c, source);
  return c;
}

json model_config_to_json(const ModelConfig& config) {
  ModelConfig c = config;
  json j = json::object();
  WriteVisitor v(j);
  visit_config(v, c);
  return j;
}

ModelConfig load_model_config(const std::string& path) {
  std::ifstream in(path);
  GEARS_CHECK(in.good(), path, ": cannot open the configuration file");
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    GEARS_FAIL(path, ": not valid JSON (", e.what(), ")");
  }
  return model_config_from_json(j, path);
}

void validate(const ModelConfig& c, const std::string& source) {
  auto positive = [&](long long v, const char* key) {
    GEARS_CHECK(v > 0, source, ": '", key, "' must be positive, got ", v);
  };
  auto widths = [&](const std::vector<int>& v, const char* key, bool allow_empty) {
    GEARS_CHECK(allow_empty || !v.empty(), source, ": '", key, "' must list at least one width");
    for (int w : v) GEARS_CHECK(w > 0, source, ": '", key, "' has a non-positive width ", w);
  };
  GEARS_CHECK(c.device == "cpu" || c.device.rfind("cuda", 0) == 0, source,
              ": 'device' must be \"cpu\" or \"cuda\" (or \"cuda:N\"), got \"", c.device, "\"");
  GEARS_CHECK(c.cube.side > 0, source, ": 'sensors.cube.side' must be positive, got ", c.cube.side);
  positive(c.cube.num_points, "sensors.cube.points");
  positive(c.cube.surface_samples, "sensors.cube.surface_samples");
  positive(c.trajectory.samples, "sensors.trajectory.samples");
  GEARS_CHECK(c.trajectory.samples % 2 == 1, source,
              ": 'sensors.trajectory.samples' must be odd (centred on the frame), got ",
              c.trajectory.samples);
  positive(c.trajectory.step, "sensors.trajectory.step");
  GEARS_CHECK(c.trajectory.fps > 0, source, ": 'sensors.trajectory.fps' must be positive");
  GEARS_CHECK(c.local.radius >= 0, source, ": 'sensors.local.radius' must be >= 0 (0 disables)");
  positive(c.local.max_points, "sensors.local.max_points");
  positive(c.local.surface_samples, "sensors.local.surface_samples");
  GEARS_CHECK(c.rays.directions >= 0, source,
              ": 'sensors.rays.directions' must be >= 0 (0 disables), got ", c.rays.directions);
  GEARS_CHECK(c.rays.max_distance > 0, source, ": 'sensors.rays.max_distance' must be > 0, got ",
              c.rays.max_distance);
  widths(c.joint_init.encoder_hidden, "model.joint_init.encoder", false);
  positive(c.joint_init.object_feature, "model.joint_init.object_feature");
  widths(c.joint_init.head_hidden, "model.joint_init.head", true);
  GEARS_CHECK(c.joint_init.dropout >= 0 && c.joint_init.dropout < 1, source,
              ": 'model.joint_init.dropout' must be in [0, 1)");
  widths(c.local_net.hidden, "model.local_net.hidden", false);
  positive(c.local_net.out, "model.local_net.out");
  widths(c.local_net.embed_hidden, "model.local_net.embed_hidden", true);
  positive(c.local_net.embed_out, "model.local_net.embed_out");
  GEARS_CHECK(c.local_net.pool == "mean" || c.local_net.pool == "max", source,
              ": 'model.local_net.pool' must be \"mean\" or \"max\", got \"", c.local_net.pool,
              "\"");
  GEARS_CHECK(c.displacement.mixer == "attention" || c.displacement.mixer == "fc", source,
              ": 'model.displacement.mixer' must be \"attention\" or \"fc\", got \"",
              c.displacement.mixer, "\"");
  positive(c.displacement.blocks, "model.displacement.blocks");
  positive(c.displacement.heads, "model.displacement.heads");
  positive(c.displacement.ffn, "model.displacement.ffn");
  GEARS_CHECK(c.d_model() % c.displacement.heads == 0, source,
              ": the transformer width d = local_net.out + local_net.embed_out = ", c.d_model(),
              " must be divisible by 'model.displacement.heads' = ", c.displacement.heads);
  GEARS_CHECK(c.d_model() % 4 == 0, source, ": the transformer width d = ", c.d_model(),
              " must be divisible by 4 (2-D sinusoidal position code)");
  GEARS_CHECK(c.displacement.dropout >= 0 && c.displacement.dropout < 1, source,
              ": 'model.displacement.dropout' must be in [0, 1)");
  positive(c.train.window, "train.window");
  positive(c.train.stride, "train.stride");
  positive(c.train.batch, "train.batch");
  GEARS_CHECK(c.train.init_noise >= 0 && c.train.init_noise < 0.1, source,
              ": 'train.init_noise' must be in [0, 0.1) m, got ", c.train.init_noise);
  GEARS_CHECK(c.train.disp_loss == "squared" || c.train.disp_loss == "distance", source,
              ": 'train.disp_loss' must be \"squared\" or \"distance\", got \"", c.train.disp_loss,
              "\"");
  GEARS_CHECK(c.train.init_bend >= 0 && c.train.init_bend <= 1, source,
              ": 'train.init_bend' must be in [0, 1] rad, got ", c.train.init_bend);
  GEARS_CHECK(c.train.lr > 0 && c.train.lr_min >= 0 && c.train.lr_min <= c.train.lr, source,
              ": need 0 <= 'train.lr_min' <= 'train.lr' and 'train.lr' > 0");
  positive(c.train.t0_epochs, "train.t0_epochs");
  positive(c.train.epochs, "train.epochs");
  positive(c.inference.refine_iterations, "inference.refine_iterations");
  positive(c.train.refine_passes, "train.refine_passes");
  GEARS_CHECK(c.train.refine_passes == 1 || c.train.refine_passes == c.inference.refine_iterations,
              source, ": 'train.refine_passes' (", c.train.refine_passes,
              ") unrolls the refinement in training, so 'inference.refine_iterations' must be the "
              "same, got ",
              c.inference.refine_iterations, "; set both");
}

}  // namespace gears
