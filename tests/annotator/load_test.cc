// Load: 50 clients, each saving its own dialogue over and over for 30 s (IMDIAL_ANNOTATOR_LOAD_SECONDS
// overrides) and until it has saved 3 times, on loopback (no timing decides the outcome). Every save must be accounted for: each client's last save is what the
// file holds, the server counted exactly the saves the clients saw succeed, the file reads back
// valid, and no other record changed.
#include <simdjson.h>

#include <atomic>
#include <cstdlib>

#include "fixture.h"
#include "imdial/validators/validate.h"

namespace imdial::annotator::testing {
namespace {

constexpr int kClients = 50;

struct ClientLog {
  std::size_t saves = 0;
  std::size_t failures = 0;
  std::size_t transport_errors = 0;  // the connection failed; the save was then looked up
  std::string last_failure;
  std::string last_utterance;  // what this client saved last
  std::string last_revision;
};

constexpr std::size_t kMinSaves = 3;    // per client, whatever the load
constexpr int kCeilingSeconds = 600;    // after the load's end, for those saves

double load_seconds() {
  const char* env = std::getenv("IMDIAL_ANNOTATOR_LOAD_SECONDS");
  return env && *env ? std::atof(env) : 30.0;
}

TEST(AnnotatorLoad, FiftyClientsSavingDifferentRecordsLoseNothing) {
  Fixture f(kClients);
  f.options.threads = kClients + 4;  // no client waits in the queue behind a connection
  Running run(f.options);
  ASSERT_TRUE(run.ok()) << run.error();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(load_seconds());
  const auto ceiling = deadline + std::chrono::seconds(kCeilingSeconds);
  std::vector<ClientLog> logs(kClients);
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.emplace_back([&, i] {
      ClientLog& log = logs[static_cast<std::size_t>(i)];
      auto c = run.client();
      const std::string path = "/api/records/" + std::to_string(i);
      auto opened = c.Get(path.c_str());
      if (!opened || opened->status != 200) {
        log.failures++;
        log.last_failure = "open failed";
        return;
      }
      simdjson::dom::parser p;
      simdjson::dom::element e = p.parse(opened->body);
      std::string revision{std::string_view(e["revision"])};
      const std::string result = simdjson::minify(e["task"]["annotations"].at(0)["result"]);
      const std::string original = "\"I am thirsty (dialogue " + std::to_string(i) + ")\"";
      const std::size_t at = result.find(original);
      if (at == std::string::npos) {
        log.failures++;
        log.last_failure = "no utterance in the result";
        return;
      }
      // Saves for the load's duration and, however loaded the machine, until this client has
      // saved a few times; a client that cannot within the ceiling fails, loudly.
      for (std::size_t k = 1; std::chrono::steady_clock::now() < deadline || log.saves < kMinSaves; ++k) {
        if (std::chrono::steady_clock::now() > ceiling) {
          log.failures++;
          log.last_failure = "fewer than " + std::to_string(kMinSaves) + " saves within " +
                             std::to_string(kCeilingSeconds) + " s of the load's end";
          break;
        }
        const std::string utterance = "I am thirsty (dialogue " + std::to_string(i) + ", save " + std::to_string(k) + ")";
        std::string edited = result;
        edited.replace(at, original.size(), "\"" + utterance + "\"");
        const std::string body = "{\"revision\":\"" + revision + "\",\"result\":" + edited + "}";
        auto res = c.Post(path.c_str(), body, "application/json");
        if (!res) {
          // A transport error on a loaded machine says nothing about the save: look it up, as a
          // page would on reconnecting. Either it landed (and counts) or the file still holds the
          // previous save; anything else is a failure.
          log.transport_errors++;
          auto now = c.Get(path.c_str());
          if (!now || now->status != 200) {
            log.failures++;
            log.last_failure = "lookup after " + httplib::to_string(res.error()) + " failed";
            continue;
          }
          simdjson::dom::parser np;
          simdjson::dom::element n = np.parse(now->body);
          const std::string current = simdjson::minify(n["task"]["annotations"].at(0)["result"]);
          const std::string now_revision{std::string_view(n["revision"])};
          if (current.find("\"" + utterance + "\"") != std::string::npos) {
            log.saves++;
            log.last_utterance = utterance;
          } else if (now_revision != revision) {
            log.failures++;
            log.last_failure = "after a transport error the record changed to something else";
          }
          revision = now_revision;
          log.last_revision = revision;
          continue;
        }
        if (res->status != 200) {
          log.failures++;
          log.last_failure = std::to_string(res->status) + " " + res->body;
          continue;
        }
        simdjson::dom::parser rp;
        simdjson::dom::element r = rp.parse(res->body);
        revision = std::string(std::string_view(r["revision"]));
        log.saves++;
        log.last_utterance = utterance;
        log.last_revision = revision;
      }
    });
  }
  for (auto& t : clients) t.join();

  std::size_t total = 0, transport_errors = 0;
  for (int i = 0; i < kClients; ++i) transport_errors += logs[static_cast<std::size_t>(i)].transport_errors;
  for (int i = 0; i < kClients; ++i) {
    const ClientLog& log = logs[static_cast<std::size_t>(i)];
    EXPECT_EQ(log.failures, 0u) << "client " << i << ": " << log.last_failure;
    EXPECT_GE(log.saves, kMinSaves) << "client " << i;
    total += log.saves;
  }
  EXPECT_EQ(run.server().saves(), total);

  LoadedDataset after = read_imdial_file(f.dataset);
  ASSERT_TRUE(after.ok()) << after.errors.front().str();
  ASSERT_EQ(after.records.size(), static_cast<std::size_t>(kClients));
  for (int i = 0; i < kClients; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    Record expected = f.records[idx];
    expected.utterance = logs[idx].last_utterance;
    EXPECT_EQ(after.records[idx], expected) << "record " << i;
    if (logs[idx].saves) {
      EXPECT_EQ(revision_of(after.records[idx]), logs[idx].last_revision);
    }
  }
  validators::ValidateOptions vo;
  vo.inputs = {f.dataset};
  vo.data_dir = f.options.data_dir;
  auto report = validators::validate(vo);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->errors, 0u) << validators::format_report_text(*report);
  std::cout << "load: " << total << " saves by " << kClients << " clients in " << load_seconds() << " s ("
            << transport_errors << " transport errors, each looked up)\n";
}

}  // namespace
}  // namespace imdial::annotator::testing
