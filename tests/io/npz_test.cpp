/// @file
/// @brief .npy/.npz: files from numpy load here, ours load in numpy, refusals, typed access.
#include "gears/io/npz.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "gears/core/error.hpp"
#include "io_test_util.hpp"

using namespace gears;
using gears::test::ScratchDir;

namespace {

// Expects `fn` to throw gears::Error whose message contains every part.
template <typename Fn>
void expect_error(Fn&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected gears::Error naming " << *parts.begin();
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) {
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    }
  }
}

}  // namespace

TEST(Npz, LoadsWhatNumpyWrites) {
  GEARS_REQUIRE_NUMPY();
  ScratchDir dir;
  for (const char* fn : {"savez_compressed", "savez"}) {
    const std::string path = dir.file(std::string(fn) + ".npz");
    ASSERT_EQ(gears::test::run_python(dir, std::string("np.") + fn + "('" + path + R"(',
    f32=np.arange(6, dtype=np.float32).reshape(2, 3) * 0.5,
    f64=np.array([1.5, -2.25, 1e300, 3.0]),
    i32=np.array([[0, 1, 2], [2, 3, -7]], dtype=np.int32),
    i64=np.arange(32, dtype=np.int64).reshape(2, 16) - 1,
    u8=np.array([0, 7, 255], dtype=np.uint8),
    b=np.array([True, False, True]),
    side=np.array('right'),
    names=np.array(['ab', 'h\u00e9llo', '']),
    fps=30.0,
    joints=np.arange(2 * 21 * 3, dtype=np.float32).reshape(2, 21, 3),
    empty=np.zeros((0, 3), dtype=np.float32))
)"),
              0);
    const Npz z = Npz::load(path);
    EXPECT_EQ(z.source(), path);
    ASSERT_EQ(z.size(), 11u);
    EXPECT_EQ(z.keys().front(), "f32");

    EXPECT_EQ(z.array("f32").dtype, DType::kFloat32);
    const Points p = z.points("f32", 2);
    EXPECT_FLOAT_EQ(p(1, 2), 2.5f);
    EXPECT_FLOAT_EQ(p(0, 1), 0.5f);

    EXPECT_EQ(z.array("f64").dtype, DType::kFloat64);
    EXPECT_DOUBLE_EQ(z.array("f64").value(2), 1e300);
    const Eigen::VectorXf v = z.vector("f64", 4);
    EXPECT_FLOAT_EQ(v(1), -2.25f);

    const Faces f = z.faces("i32");
    EXPECT_EQ(f(1, 2), -7);
    const MatrixXfR k = z.matrix("i64", 2, 16);
    EXPECT_FLOAT_EQ(k(1, 15), 30.0f);
    EXPECT_EQ(z.array("i64").dtype, DType::kInt64);
    const MatrixXiR ki = z.imatrix("i64", 2, 16);
    EXPECT_EQ(ki(0, 0), -1);
    EXPECT_EQ(ki(1, 15), 30);

    EXPECT_EQ(z.ivector("u8")(2), 255);
    EXPECT_EQ(z.array("b").dtype, DType::kBool);
    EXPECT_EQ(z.ivector("b"), Eigen::Vector3i(1, 0, 1));

    EXPECT_EQ(z.str("side"), "right");
    EXPECT_TRUE(z.shape("side").empty());
    const std::vector<std::string> names = z.array("names").strings();
    ASSERT_EQ(names.size(), 3u);
    EXPECT_EQ(names[1], "h\xc3\xa9llo");
    EXPECT_EQ(names[2], "");
    EXPECT_DOUBLE_EQ(z.scalar("fps"), 30.0);

    z.check_shape("joints", {-1, 21, 3});
    const MatrixXfR J = z.matrix("joints", 2, 63);
    EXPECT_FLOAT_EQ(J(1, 62), 125.0f);
    EXPECT_FLOAT_EQ(J(1, 3 * 4 + 1), 63.0f + 13.0f);
    EXPECT_EQ(z.points("empty").rows(), 0);
  }
}

TEST(Npz, NumpyLoadsWhatWeWrite) {
  GEARS_REQUIRE_NUMPY();
  ScratchDir dir;
  Npz z;
  Points p(2, 3);
  p << 1, 2, 3, -4.5f, 5, 6e-3f;
  z.set("points", p);
  MatrixXfR j = MatrixXfR::Zero(3, 63);
  for (int i = 0; i < j.size(); ++i) j.data()[i] = 0.25f * i;
  z.set("joints", j, {3, 21, 3});
  Faces f(1, 3);
  f << 0, 1, 2;
  z.set("f", f);
  z.set_int("ids", Eigen::Vector3i(744, 320, -1));
  z.set_int("kintree_table", {-1, 0, 1, 0, 1, 2}, {2, 3});
  z.set_string("side", "left");
  z.set_string("word", "gr\xc3\xbc\xc3\x9f");  // "grüß"
  z.set_scalar("fps", 120.0);
  z.set("betas", Eigen::VectorXf::LinSpaced(10, 0, 0.9f).eval());
  const bool flags[3] = {true, false, true};
  z.set("mask", NpyArray::make(flags, {3}));
  const uint8_t bytes[2] = {0, 200};
  z.set("u8", NpyArray::make(bytes, {2}));
  for (bool compress : {true, false}) {
    const std::string path = dir.file(compress ? "c.npz" : "s.npz");
    z.save(path, compress);
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(::getpid())));
    ASSERT_EQ(gears::test::run_python(dir, "z = np.load('" + path + R"(')
import zipfile
info = zipfile.ZipFile(')" + path + R"(').infolist()
assert all(i.compress_type == )" + (compress ? "zipfile.ZIP_DEFLATED" : "zipfile.ZIP_STORED") +
                                               R"( for i in info), info
assert list(z.keys())[:3] == ['points', 'joints', 'f'], list(z.keys())
assert z['points'].dtype == np.float32 and z['points'].shape == (2, 3)
assert np.allclose(z['points'], [[1, 2, 3], [-4.5, 5, 6e-3]])
assert z['joints'].shape == (3, 21, 3) and z['joints'][2, 20, 2] == 0.25 * 188
assert z['f'].dtype == np.int32 and z['f'].tolist() == [[0, 1, 2]]
assert z['ids'].dtype == np.int32 and z['ids'].tolist() == [744, 320, -1]
assert z['kintree_table'].dtype == np.int64 and z['kintree_table'].tolist() == [[-1, 0, 1], [0, 1, 2]]
assert z['side'].shape == () and str(z['side']) == 'left', repr(z['side'])
assert str(z['word']) == 'gr\u00fc\u00df' and z['word'].dtype == np.dtype('<U4')
assert z['fps'].dtype == np.float64 and float(z['fps']) == 120.0
assert np.allclose(z['betas'], np.linspace(0, 0.9, 10))
assert z['mask'].dtype == bool and z['mask'].tolist() == [True, False, True]
assert z['u8'].dtype == np.uint8 and z['u8'].tolist() == [0, 200]
)"),
              0);
    // And our own reader gets back the same bytes.
    const Npz back = Npz::load(path);
    EXPECT_EQ(back.keys(), z.keys());
    for (const std::string& key : z.keys()) {
      EXPECT_EQ(back.array(key).data, z.array(key).data) << key;
      EXPECT_EQ(back.shape(key), z.shape(key)) << key;
    }
    EXPECT_EQ(back.str("word"), "gr\xc3\xbc\xc3\x9f");
  }
}

TEST(Npz, NpyBothWays) {
  GEARS_REQUIRE_NUMPY();
  ScratchDir dir;
  const std::string ours = dir.file("ours.npy"), theirs = dir.file("theirs.npy");
  const double vals[6] = {0.5, 1, 2, 3, 4, -5};
  save_npy(ours, NpyArray::make(vals, {3, 2}));
  ASSERT_EQ(gears::test::run_python(dir, "a = np.load('" + ours + R"(')
assert a.dtype == np.float64 and a.shape == (3, 2) and a[2, 1] == -5 and a[0, 0] == 0.5
np.save(')" + theirs + "', np.arange(12, dtype=np.int64).reshape(3, 4) * 3)"),
            0);
  const NpyArray a = load_npy(theirs);
  EXPECT_EQ(a.dtype, DType::kInt64);
  EXPECT_EQ(a.shape, (std::vector<int64_t>{3, 4}));
  EXPECT_DOUBLE_EQ(a.value(11), 33.0);
}

TEST(Npz, RefusesWhatGearsDoesNotRead) {
  GEARS_REQUIRE_NUMPY();
  ScratchDir dir;
  const std::string path = dir.file("odd.npz");
  ASSERT_EQ(gears::test::run_python(dir, "np.savez('" + path + R"(',
    good=np.ones((2, 3), dtype=np.float32),
    fortran=np.asfortranarray(np.ones((2, 3), dtype=np.float32)),
    obj=np.array([{'a': 1}], dtype=object),
    big=np.ones(3, dtype='>f4'),
    half=np.ones(3, dtype=np.float16),
    rec=np.zeros(2, dtype=[('x', '<f4'), ('y', '<i4')]))
np.save(')" + dir.file("fortran.npy") + "', np.asfortranarray(np.ones((2, 3))))"),
            0);
  const Npz z = Npz::load(path);  // the readable keys still load
  EXPECT_EQ(z.points("good").rows(), 2);
  EXPECT_TRUE(z.has("obj"));
  EXPECT_EQ(z.size(), 1u);
  EXPECT_EQ(z.keys().size(), 6u);
  expect_error([&] { z.array("fortran"); }, {path, "'fortran'", "Fortran", "ascontiguousarray"});
  expect_error([&] { z.points("obj"); }, {path, "'obj'", "object"});
  expect_error([&] { z.vector("big"); }, {path, "'big'", "big-endian", "newbyteorder"});
  expect_error([&] { z.vector("half"); }, {path, "'half'", "<f2", "astype"});
  expect_error([&] { z.array("rec"); }, {path, "'rec'", "structured"});
  EXPECT_NE(z.unsupported_reason("half"), "");
  EXPECT_EQ(z.unsupported_reason("good"), "");
  expect_error([&] { load_npy(dir.file("fortran.npy")); }, {"fortran.npy", "Fortran"});
}

TEST(Npz, TypedGettersCheckShapeAndDtype) {
  ScratchDir dir;
  Npz z;
  z.set("p", Points::Zero(4, 3).eval());
  z.set("m", MatrixXfR::Ones(2, 5).eval());
  z.set_string("s", "x");
  z.set_scalar("t", 2.0);
  z.set("v", Eigen::VectorXf::Ones(3).eval());
  const std::string path = dir.file("shapes.npz");
  z.save(path);
  const Npz r = Npz::load(path);
  expect_error([&] { r.points("m"); }, {path, "'m'", "(2,5)", "(*,3)"});
  expect_error([&] { r.points("p", 5); }, {path, "'p'", "(4,3)", "(5,3)"});
  expect_error([&] { r.matrix("m", 3, -1); }, {path, "'m'", "(2,5)", "(3,*)"});
  expect_error([&] { r.vector("m"); }, {path, "'m'", "(2,5)", "(*,)"});
  expect_error([&] { r.ivector("v"); }, {path, "'v'", "float32", "int32"});
  expect_error([&] { r.faces("p"); }, {path, "'p'", "integers"});
  expect_error([&] { r.imatrix("m"); }, {path, "'m'", "integers"});
  expect_error([&] { r.imatrix("v"); }, {path, "'v'", "(3,)"});
  expect_error([&] { r.str("t"); }, {path, "'t'", "string"});
  expect_error([&] { r.scalar("s"); }, {path, "'s'", "string array"});
  expect_error([&] { r.scalar("v"); }, {path, "'v'", "(3,)", "single number"});
  expect_error([&] { r.points("nope"); }, {path, "'nope'", "missing", "p, m, s, t, v"});
  expect_error([&] { r.check_shape("m", {2, 5, 1}); }, {"(2,5)", "(2,5,1)"});
  expect_error([&] { z.set("bad", MatrixXfR::Ones(2, 5).eval(), {3, 3}); }, {"bad", "(3,3)"});
  Npz big;
  big.set_int("i", {int64_t{1} << 40}, {1});
  expect_error([&] { big.ivector("i"); }, {"'i'", "does not fit int32"});
  // set() replaces in place, keeping the key order.
  z.set_scalar("p", 1.0);
  EXPECT_EQ(z.keys().front(), "p");
  EXPECT_DOUBLE_EQ(z.scalar("p"), 1.0);
  z.remove("p");
  EXPECT_FALSE(z.has("p"));
}

TEST(Npz, FileErrorsNameTheFile) {
  ScratchDir dir;
  expect_error([&] { Npz::load(dir.file("missing.npz")); }, {"missing.npz", "no such file"});
  const std::string junk = dir.file("junk.npz");
  gears::test::write_text(junk, "this is not a zip archive at all");
  expect_error([&] { Npz::load(junk); }, {"junk.npz", "numpy.savez"});
  const std::string npy = dir.file("one.npy");
  const float one = 1.0f;
  save_npy(npy, NpyArray::make(&one, {}));
  expect_error([&] { Npz::load(npy); }, {"one.npy", "load_npy"});
  Npz z;
  z.set_scalar("a", 1);
  expect_error([&] { z.save(dir.file("no/such/folder/x.npz")); }, {"does not exist"});
  // Truncated archive data: cut a stored archive in the middle of the array.
  const std::string full = dir.file("full.npz");
  z.set("big", MatrixXfR::Ones(100, 100).eval());
  z.save(full, false);
  std::filesystem::resize_file(full, std::filesystem::file_size(full) / 2);
  EXPECT_THROW(Npz::load(full), Error);
  // Damaged compressed data: the entry's bytes changed in the middle of the deflate stream.
  const std::string damaged = dir.file("damaged.npz");
  Npz noisy;
  noisy.set("noise", MatrixXfR::Random(200, 50).eval());
  noisy.save(damaged, true);
  std::string bytes = gears::test::read_text(damaged);
  for (std::size_t k = bytes.size() / 2; k < bytes.size() / 2 + 64; ++k) bytes[k] = char(~bytes[k]);
  gears::test::write_text(damaged, bytes);
  expect_error([&] { Npz::load(damaged); }, {"damaged.npz", "noise.npy", "damaged"});
}

TEST(Npz, EmptyArchiveAndOverwrite) {
  GEARS_REQUIRE_NUMPY();
  ScratchDir dir;
  const std::string path = dir.file("e.npz");
  Npz().save(path);
  EXPECT_TRUE(Npz::load(path).empty());
  ASSERT_EQ(gears::test::run_python(dir, "assert len(np.load('" + path + "').files) == 0"), 0);
  Npz z;
  z.set_scalar("x", 3.0);
  z.save(path);  // replaces the existing file
  EXPECT_DOUBLE_EQ(Npz::load(path).scalar("x"), 3.0);
}
