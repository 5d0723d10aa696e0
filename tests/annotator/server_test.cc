// The annotator's HTTP handlers over a real loopback socket: reading, saving, revision conflicts,
// validation refusals, image confinement, directory listings, body limits, tokens.
#include <simdjson.h>

#include <atomic>
#include <filesystem>

#include "fixture.h"
#include "imdial/formats/imdial_io.h"

namespace imdial::annotator::testing {
namespace {

using imdial::testing::slurp;
using imdial::testing::spit;

struct Opened {
  std::string revision;
  std::string result;  // the annotation result as JSON text
  bool editable = false;
};

Opened open_record(httplib::Client& c, int index) {
  Opened o;
  auto res = c.Get(("/api/records/" + std::to_string(index)).c_str());
  EXPECT_TRUE(res);
  if (!res) return o;
  EXPECT_EQ(res->status, 200) << res->body;
  simdjson::dom::parser p;
  simdjson::dom::element e = p.parse(res->body);
  o.revision = std::string(std::string_view(e["revision"]));
  o.editable = bool(e["editable"]);
  o.result = simdjson::minify(e["task"]["annotations"].at(0)["result"]);
  return o;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from << " not in " << s;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

httplib::Result post_save(httplib::Client& c, int index, const std::string& revision, const std::string& result) {
  std::string body = "{\"revision\":\"" + revision + "\",\"result\":" + result + "}";
  return c.Post(("/api/records/" + std::to_string(index)).c_str(), body, "application/json");
}

std::vector<Record> on_disk(const fs::path& file) {
  LoadedDataset d = read_imdial_file(file);
  EXPECT_TRUE(d.ok());
  return d.records;
}

TEST(AnnotatorServer, ListsTheDatasetAndOpensARecordAsAnEditableTask) {
  Fixture f(3);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  auto list = c.Get("/api/dataset");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
  EXPECT_NE(list->body.find("\"id\":\"d2\""), std::string::npos) << list->body;
  Opened o = open_record(c, 1);
  EXPECT_TRUE(o.editable);
  EXPECT_EQ(o.revision.size(), 16u);
  EXPECT_NE(o.result.find("R0_target"), std::string::npos);
  EXPECT_NE(o.result.find("I am thirsty (dialogue 1)"), std::string::npos);
  auto missing = c.Get("/api/records/7");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

TEST(AnnotatorServer, SavingTheUnchangedResultLeavesTheFileAlone) {
  Fixture f(2);
  const std::string before = slurp(f.dataset);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  Opened o = open_record(c, 0);
  auto res = post_save(c, 0, o.revision, o.result);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_NE(res->body.find("\"unchanged\":true"), std::string::npos);
  EXPECT_EQ(slurp(f.dataset), before);
  EXPECT_EQ(run.server().saves(), 0u);
}

TEST(AnnotatorServer, SavesAnEditedAnswerAndAMovedBoxToTheFile) {
  Fixture f(2);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  Opened o = open_record(c, 1);
  std::string edited = replace(o.result, "No, something to drink from a bottle.", "No, the bottle.");
  // r0_0 is the cup's R0 box at x = 10 px = 1.5625 %; move it right to 1.25 % + ... = 20 px.
  edited = replace(edited, "\"x\":1.5625", "\"x\":3.125");
  auto res = post_save(c, 1, o.revision, edited);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  auto records = on_disk(f.dataset);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].rounds[0].answer, "No, the bottle.");
  // The box moved 10 px; its right edge came from x + width, so it moved too.
  EXPECT_EQ(records[1].regions[0].box, (Box{20, 10, 120, 110}));
  EXPECT_EQ(records[0], f.records[0]);
  Opened again = open_record(c, 1);
  EXPECT_NE(again.revision, o.revision);
  EXPECT_EQ(run.server().saves(), 1u);
}

TEST(AnnotatorServer, AStaleRevisionGets409AndTheFileKeepsTheFirstSave) {
  Fixture f(2);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto a = run.client();
  auto b = run.client();
  Opened oa = open_record(a, 0);
  Opened ob = open_record(b, 0);
  ASSERT_EQ(oa.revision, ob.revision);
  auto ra = post_save(a, 0, oa.revision, replace(oa.result, "Do you want the cup?", "Is it the cup?"));
  ASSERT_TRUE(ra);
  ASSERT_EQ(ra->status, 200) << ra->body;
  const std::string after_a = slurp(f.dataset);
  auto rb = post_save(b, 0, ob.revision, replace(ob.result, "Do you want the cup?", "Do you mean the cup?"));
  ASSERT_TRUE(rb);
  EXPECT_EQ(rb->status, 409) << rb->body;
  EXPECT_NE(rb->body.find("reload"), std::string::npos);
  EXPECT_EQ(slurp(f.dataset), after_a);
  EXPECT_EQ(on_disk(f.dataset)[0].rounds[0].question, "Is it the cup?");
  // After reloading, b's edit goes in on top of a's.
  Opened ob2 = open_record(b, 0);
  auto rb2 = post_save(b, 0, ob2.revision, replace(ob2.result, "Is it the cup?", "Do you mean the cup?"));
  ASSERT_TRUE(rb2);
  EXPECT_EQ(rb2->status, 200) << rb2->body;
  EXPECT_EQ(on_disk(f.dataset)[0].rounds[0].question, "Do you mean the cup?");
}

TEST(AnnotatorServer, AnInvalidRecordIsRefusedWithTheValidatorsMessage) {
  Fixture f(1);
  const std::string before = slurp(f.dataset);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  Opened o = open_record(c, 0);
  // The utterance names the target's category: not intention-oriented.
  auto res = post_save(c, 0, o.revision, replace(o.result, "I am thirsty (dialogue 0)", "Give me the bottle"));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 422) << res->body;
  EXPECT_NE(res->body.find("names-category"), std::string::npos) << res->body;
  // Two target boxes: the converter refuses the result.
  std::string two = replace(o.result, "\"rectanglelabels\":[\"R0\"]", "\"rectanglelabels\":[\"R0_target\"]");
  auto res2 = post_save(c, 0, o.revision, two);
  ASSERT_TRUE(res2);
  EXPECT_EQ(res2->status, 422) << res2->body;
  EXPECT_NE(res2->body.find("target"), std::string::npos) << res2->body;
  EXPECT_EQ(slurp(f.dataset), before);
}

TEST(AnnotatorServer, MalformedBodiesAre400AndOnlyJsonIsAccepted) {
  Fixture f(1);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  auto bad = c.Post("/api/records/0", "{not json", "application/json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  auto norev = c.Post("/api/records/0", "{\"result\":[]}", "application/json");
  ASSERT_TRUE(norev);
  EXPECT_EQ(norev->status, 400);
  auto form = c.Post("/api/records/0", "revision=x", "application/x-www-form-urlencoded");
  ASSERT_TRUE(form);
  EXPECT_EQ(form->status, 415);
}

TEST(AnnotatorServer, BodiesOverTheLimitGet413) {
  Fixture f(1);
  f.options.max_body_bytes = 64 * 1024;
  const std::string before = slurp(f.dataset);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  Opened o = open_record(c, 0);
  std::string big = replace(o.result, "I am thirsty (dialogue 0)", std::string(200 * 1024, 'a'));
  auto res = post_save(c, 0, o.revision, big);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_EQ(slurp(f.dataset), before);
}

TEST(AnnotatorServer, ImagesAreConfinedToTheImagesFolder) {
  Fixture f(1);
  fs::create_symlink(f.dir / "secret.png", f.dir / "images" / "link.png");
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  auto ok = c.Get("/img/s0.png");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(ok->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(ok->body, "\x89PNG fake 0");
  for (const char* path : {"/img/../secret.png", "/img/%2e%2e/secret.png", "/img/..%2fsecret.png", "/img/sub/../../secret.png",
                           "/img//etc/passwd", "/img/%2fetc%2fpasswd", "/img/link.png", "/img/notes.txt",
                           "/img/s0.png%00.txt", "/img/..\\secret.png", "/img/./s0.png"}) {
    auto res = c.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 404) << path;
    EXPECT_EQ(res->body.find("outside the images folder"), std::string::npos) << path;
  }
}

TEST(AnnotatorServer, NoDirectoryListingsAndOnlyTheListedFiles) {
  Fixture f(1);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  for (const char* path : {"/img/", "/img/sub", "/img/sub/", "/lsf/", "/lsf/js/", "/lsf/js/main.js", "/web/",
                           "/index.html", "/api/", "/api/records/", "/dialogues.imdial.jsonl", "/../"}) {
    auto res = c.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 404) << path;
    EXPECT_EQ(res->body.find("s0.png"), std::string::npos) << path;
  }
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("/lsf/main.js"), std::string::npos);
  auto js = c.Get("/lsf/main.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->get_header_value("Content-Type"), "application/javascript; charset=utf-8");
}

TEST(AnnotatorServer, ATokenIsCheckedOnEveryRequest) {
  Fixture f(1);
  f.options.token = "s3cret-token";
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  EXPECT_NE(run.server().url().find("?token=s3cret-token"), std::string::npos);
  auto c = run.client();
  for (const char* path : {"/", "/api/dataset", "/api/records/0", "/img/s0.png", "/lsf/main.js", "/api/config"}) {
    auto res = c.Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 401) << path;
    auto wrong = c.Get(path, {{"X-Imdial-Token", "s3cret-tokeX"}});
    ASSERT_TRUE(wrong);
    EXPECT_EQ(wrong->status, 401) << path;
    auto with_header = c.Get(path, {{"X-Imdial-Token", "s3cret-token"}});
    ASSERT_TRUE(with_header);
    EXPECT_EQ(with_header->status, 200) << path;
    auto with_query = c.Get((std::string(path) + "?token=s3cret-token").c_str());
    ASSERT_TRUE(with_query);
    EXPECT_EQ(with_query->status, 200) << path;
  }
  auto save = c.Post("/api/records/0", "{\"revision\":\"x\",\"result\":[]}", "application/json");
  ASSERT_TRUE(save);
  EXPECT_EQ(save->status, 401);
  // The page's own requests (script, style, images) carry the token as the cookie set by the URL.
  auto page = c.Get("/?token=s3cret-token");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->get_header_value("Set-Cookie"), "imdial_token=s3cret-token; Path=/; HttpOnly; SameSite=Strict");
  auto by_cookie = c.Get("/lsf/main.js", {{"Cookie", "theme=dark; imdial_token=s3cret-token"}});
  ASSERT_TRUE(by_cookie);
  EXPECT_EQ(by_cookie->status, 200);
  auto bad_cookie = c.Get("/lsf/main.js", {{"Cookie", "imdial_token=s3cret"}});
  ASSERT_TRUE(bad_cookie);
  EXPECT_EQ(bad_cookie->status, 401);
}

TEST(AnnotatorServer, OnLoopbackWithoutATokenForeignHostNamesAreRefused) {
  Fixture f(1);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  auto res = c.Get("/api/dataset", {{"Host", "attacker.example:8080"}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);
  auto local = c.Get("/api/dataset", {{"Host", "localhost:8080"}});
  ASSERT_TRUE(local);
  EXPECT_EQ(local->status, 200);
}

TEST(AnnotatorOptions, ANonLoopbackHostNeedsAToken) {
  AnnotateOptions o;
  o.dataset = "x.jsonl";
  o.images_dir = "images";
  o.host = "0.0.0.0";
  auto s = o.check();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "--token");
  o.token = "t";
  EXPECT_TRUE(o.check().ok());
  o.host = "127.0.0.1";
  o.token.clear();
  EXPECT_TRUE(o.check().ok());
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_FALSE(is_loopback_host("192.168.1.5"));
}

TEST(AnnotatorServer, RefusesAFileWithALineThatDoesNotParse) {
  Fixture f(2);
  spit(f.dataset, slurp(f.dataset) + "{\"id\": broken\n");
  auto s = AnnotatorServer::create(f.options);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().line, 3);
}

TEST(AnnotatorServer, RefusesToStartWithoutTheBundle) {
  Fixture f(1);
  fs::remove(f.dir / "lsf" / "js" / "main.js");
  auto s = AnnotatorServer::create(f.options);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("npm ci"), std::string::npos) << s.error().str();
}

TEST(AnnotatorServer, AFileChangedOnDiskIsNotOverwritten) {
  Fixture f(2);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  Opened o = open_record(c, 0);
  std::vector<Record> other = f.records;
  other[1].utterance = "I am hungry (changed by hand)";
  ASSERT_TRUE(write_imdial_file(f.dataset, other).ok());
  const std::string by_hand = slurp(f.dataset);
  auto res = post_save(c, 0, o.revision, replace(o.result, "Do you want the cup?", "Is it the cup?"));
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 409) << res->body;
  EXPECT_EQ(slurp(f.dataset), by_hand);
}

TEST(AnnotatorServer, ARecordTheConfigCannotHoldIsReadOnly) {
  Fixture f(1);
  Record two_rounds = make_record(1);
  two_rounds.id = "two";
  two_rounds.rounds.push_back(two_rounds.rounds[0]);
  two_rounds.rounds[1].ask = 1;
  two_rounds.rounds[1].question = "The bottle?";
  two_rounds.rounds[1].answer = "Yes.";
  f.records.push_back(two_rounds);
  ASSERT_TRUE(write_imdial_file(f.dataset, f.records).ok());
  const std::string before = slurp(f.dataset);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  Opened o = open_record(c, 1);
  EXPECT_FALSE(o.editable);
  auto res = post_save(c, 1, o.revision, o.result);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 422);
  EXPECT_NE(res->body.find("read-only"), std::string::npos);
  EXPECT_EQ(slurp(f.dataset), before);
}

// A box outside its image or inverted is what the annotator is for: the record opens editable
// with the finding, a save that still has the bad box is refused with it, and a save with the
// box fixed is written.
TEST(AnnotatorServer, ARecordWithABadBoxOpensEditableWithItsFindingAndCanBeFixed) {
  Fixture f(2);
  f.records[0].regions[2].box = {600, 400, 700, 480};  // x2 700 > 640
  f.records[1].regions[2].box = {500, 50, 400, 150};   // x1 > x2
  ASSERT_TRUE(write_imdial_file(f.dataset, f.records).ok());
  const std::string before = slurp(f.dataset);
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  for (int i : {0, 1}) {
    auto res = c.Get(("/api/records/" + std::to_string(i)).c_str());
    ASSERT_TRUE(res);
    EXPECT_NE(res->body.find(i == 0 ? "box-outside-image" : "box-order"), std::string::npos) << res->body;
  }
  Opened outside = open_record(c, 0);
  EXPECT_TRUE(outside.editable) << "a record with a box outside its image opens read-only";
  Opened inverted = open_record(c, 1);
  EXPECT_TRUE(inverted.editable) << "a record with an inverted box opens read-only";
  // An answer edited, the box left outside: refused with the finding, nothing written.
  auto refused = post_save(c, 0, outside.revision, replace(outside.result, "No, something to drink from a bottle.", "No."));
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 422) << refused->body;
  EXPECT_NE(refused->body.find("box-outside-image"), std::string::npos) << refused->body;
  EXPECT_EQ(slurp(f.dataset), before);
  // The box pulled inside (600 + 6.25 % of 640 = 640): saved.
  auto fixed = post_save(c, 0, outside.revision, replace(outside.result, "\"x\":93.75,\"y\":83.33333333333334,\"width\":15.625",
                                                         "\"x\":93.75,\"y\":83.33333333333334,\"width\":6.25"));
  ASSERT_TRUE(fixed);
  ASSERT_EQ(fixed->status, 200) << fixed->body;
  auto records = on_disk(f.dataset);
  EXPECT_EQ(records[0].regions[2].box, (Box{600, 400, 640, 480}));
  EXPECT_EQ(records[1], f.records[1]);
}

}  // namespace
}  // namespace imdial::annotator::testing

namespace imdial::annotator::testing {
namespace {

TEST(AnnotateCommand, RefusesANetworkHostWithoutATokenInOneLine) {
  Fixture f(1);
  auto r = imdial::testing::run_imdial({"annotate", f.dataset.string(), "--images", (f.dir / "images").string(),
                                        "--host", "0.0.0.0", "--port", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--token"), std::string::npos) << r.err;
  EXPECT_EQ(imdial::testing::lines_of(r.err).size(), 1u) << r.err;
}

// A dataset ingested with --no-images holds Label Studio references (converters/LABELSTUDIO.md):
// without --image-root the annotator refuses at the start in one line naming the record and the
// fix; with it the references resolve under the root (the upload prefix stripped) and open editable.
TEST(AnnotateCommand, LabelStudioReferencesNeedTheImageRoot) {
  Fixture f(2);
  for (auto& r : f.records) r.image.file = "/data/upload/3/1f2e3d4c-" + fs::path(r.image.file).filename().string();
  ASSERT_TRUE(write_imdial_file(f.dataset, f.records).ok());
  auto refused = AnnotatorServer::create(f.options);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().str(), f.dataset.string() + ":1: image.file: record 'd0': image '/data/upload/3/1f2e3d4c-s0.png' is a "
                                   "Label Studio reference, not a local file (ingested with --no-images): give --image-root "
                                   "DIR, the folder holding them");
  auto r = imdial::testing::run_imdial({"annotate", f.dataset.string(), "--images", (f.dir / "images").string(), "--port", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "imdial: " + refused.error().str() + "\n");
  f.options.roots.images = f.dir / "images";
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  auto c = run.client();
  EXPECT_TRUE(open_record(c, 1).editable);
  auto img = c.Get("/img/s1.png");
  ASSERT_TRUE(img);
  EXPECT_EQ(img->status, 200);
  EXPECT_EQ(img->body, "\x89PNG fake 1");
}

TEST(AnnotateCommand, NamesTheBadLineOfTheDataset) {
  Fixture f(1);
  imdial::testing::spit(f.dataset, "{\"id\": 1}\n");
  auto r = imdial::testing::run_imdial({"annotate", f.dataset.string(), "--images", (f.dir / "images").string(), "--port", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(f.dataset.string() + ":1:"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace imdial::annotator::testing
