// The HTML report in a real browser (Debian's headless Chromium): the demo's page and a Monte-Carlo
// page load with no console message at all (the page has no script, so any message is an error: a
// blocked load, a parse problem), the browser's DOM keeps every plot, every plot is laid out with a
// non-empty box, all its marks inside it, no two plots overlap, nothing is wider than the window,
// and a screenshot shows ink inside every plot's box. Skipped when no Chromium is installed
// (scripts/install-deps.sh installs it).
//
// The layout is read by a copy of the page with a check script added (and the page's policy
// widened to run it); the console check loads the page as written.
//   EYEINHAND_CHROMIUM: the browser (default: chromium on PATH)
//   EYEINHAND_REPORT_SCREENSHOT: also copy the demo page's screenshot there
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "eyeinhand/image/image_io.h"

namespace eyeinhand {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string FindChromium() {
  if (const char* env = std::getenv("EYEINHAND_CHROMIUM"); env && *env) return env;
  for (const char* name : {"chromium", "chromium-browser"}) {
    if (Shell(std::string("command -v ") + name + " >/dev/null 2>&1") == 0) return name;
  }
  return "";
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

class ReportInBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    chromium_ = FindChromium();
    if (chromium_.empty()) GTEST_SKIP() << "no chromium installed (scripts/install-deps.sh installs it)";
    dir_ = fs::temp_directory_path() / ("eyeinhand_browser_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Headless Chromium as this machine's notes say (no background networking: the network is closed),
  // a fresh profile per run, one device pixel per CSS pixel.
  int Chromium(const std::string& args, const fs::path& out, const fs::path& err) {
    const fs::path profile = dir_ / ("profile" + std::to_string(runs_++));
    const std::string cmd = "timeout 180 " + chromium_ +
                            " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                            "--disable-background-networking --disable-component-update --disable-sync "
                            "--hide-scrollbars --force-device-scale-factor=1 --user-data-dir=" +
                            profile.string() + " " + args + " >" + out.string() + " 2>" + err.string() + " </dev/null";
    return Shell(cmd);
  }

  struct PageCheck {
    fs::path screenshot;
    std::vector<std::string> problems;  // one line each; empty: the page passed
  };

  // Runs every check on one page.
  PageCheck CheckPage(const fs::path& page, const std::string& tag) {
    PageCheck out;
    auto problem = [&](bool bad, const std::string& what) {
      if (bad) out.problems.push_back(tag + ": " + what);
    };
    const std::string html = ReadFile(page);
    const int figures = Count(html, "<figure class=\"plot\"");
    problem(figures == 0, "no plot in the page");

    // 1. The page as written: no console message, and the browser's DOM keeps every plot.
    const fs::path dom = dir_ / (tag + ".dom"), log = dir_ / (tag + ".log");
    problem(Chromium("--enable-logging=stderr --v=0 --window-size=1400,900 --dump-dom file://" + page.string(), dom,
                     log) != 0,
            "chromium failed: " + ReadFile(log));
    const std::string console = ReadFile(log);
    std::string messages;
    std::istringstream lines(console);
    for (std::string line; std::getline(lines, line);)
      if (line.find(":CONSOLE") != std::string::npos) messages += line + "\n";
    problem(!messages.empty(), "console: " + messages);
    const std::string dumped = ReadFile(dom);
    problem(Count(dumped, "<figure class=\"plot\"") != figures, "the browser's DOM lost plots");
    problem(dumped.find("</html>") == std::string::npos, "no DOM dumped");

    // 2. Layout, by a copy with a check script.
    std::string checked = html;
    const std::string csp = "default-src 'none'; style-src 'unsafe-inline'";
    if (checked.find(csp) == std::string::npos) {
      problem(true, "no Content-Security-Policy");
      return out;
    }
    checked.replace(checked.find(csp), csp.size(), csp + "; script-src 'unsafe-inline'");
    const std::string script = R"(<pre id="layout-check" hidden></pre><script>
(function () {
  const out = {figures: [], resources: performance.getEntriesByType('resource').length,
               width: document.documentElement.scrollWidth, height: document.documentElement.scrollHeight};
  for (const f of document.querySelectorAll('figure.plot')) {
    const svg = f.querySelector('svg');
    const b = svg.getBoundingClientRect();
    const marks = svg.querySelectorAll('.mark');
    let outside = 0, empty = 0;
    for (const m of marks) {
      const r = m.getBoundingClientRect();
      if (r.width + r.height <= 0 && m.tagName !== 'path') ++empty;
      if (r.left < b.left - 1 || r.right > b.right + 1 || r.top < b.top - 1 || r.bottom > b.bottom + 1) ++outside;
    }
    out.figures.push({kind: f.dataset.plot, declared: +f.dataset.marks, marks: marks.length, outside: outside,
                      empty: empty, x: b.left + window.scrollX, y: b.top + window.scrollY, w: b.width, h: b.height});
  }
  document.getElementById('layout-check').textContent = JSON.stringify(out);
})();
</script>
)";
    checked.insert(checked.rfind("</body>"), script);
    const fs::path copy = dir_ / (tag + "_checked.html");
    std::ofstream(copy, std::ios::binary) << checked;
    const fs::path dom2 = dir_ / (tag + "_checked.dom"), log2 = dir_ / (tag + "_checked.log");
    problem(Chromium("--window-size=1400,900 --dump-dom file://" + copy.string(), dom2, log2) != 0,
            "chromium failed: " + ReadFile(log2));
    const std::string d2 = ReadFile(dom2);
    std::smatch m;
    const std::regex re("<pre id=\"layout-check\"[^>]*>([^<]*)</pre>");
    if (!std::regex_search(d2, m, re)) {
      problem(true, "no layout result: " + ReadFile(log2));
      return out;
    }
    std::string text = m[1];
    for (auto [from, to] : {std::pair{"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
      for (std::size_t p = text.find(from); p != std::string::npos; p = text.find(from, p + 1))
        text.replace(p, std::string(from).size(), to);
    }
    const nlohmann::json layout = nlohmann::json::parse(text);
    problem(layout["resources"] != 0, "the page loaded " + layout["resources"].dump() + " resources");
    problem(layout["width"].get<int>() > 1400, "wider than the window");
    const auto& f = layout["figures"];
    problem(static_cast<int>(f.size()) != figures, "plots laid out: " + std::to_string(f.size()));
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string what = tag + " plot " + std::to_string(i) + " (" + f[i]["kind"].get<std::string>() + ")";
      problem(f[i]["w"].get<double>() <= 100.0 || f[i]["h"].get<double>() <= 100.0, what + ": box too small");
      problem(f[i]["marks"].get<int>() == 0, what + ": no marks");
      problem(f[i]["marks"] != f[i]["declared"], what + ": marks differ from data-marks");
      problem(f[i]["outside"] != 0, what + ": marks outside the plot");
      problem(f[i]["empty"] != 0, what + ": marks with an empty box");
      for (std::size_t k = 0; k < i; ++k) {
        const bool apart = f[i]["x"].get<double>() >= f[k]["x"].get<double>() + f[k]["w"].get<double>() ||
                           f[k]["x"].get<double>() >= f[i]["x"].get<double>() + f[i]["w"].get<double>() ||
                           f[i]["y"].get<double>() >= f[k]["y"].get<double>() + f[k]["h"].get<double>() ||
                           f[k]["y"].get<double>() >= f[i]["y"].get<double>() + f[i]["h"].get<double>();
        problem(!apart, what + " overlaps plot " + std::to_string(k));
      }
    }

    // 3. A screenshot of the whole page: its size, and ink in every plot's box.
    const int height = layout["height"].get<int>();
    const fs::path shot = dir_ / (tag + ".png"), log3 = dir_ / (tag + "_shot.log");
    problem(Chromium("--window-size=1400," + std::to_string(height) + " --screenshot=" + shot.string() + " file://" +
                         copy.string(),
                     dir_ / (tag + "_shot.out"), log3) != 0,
            "chromium failed: " + ReadFile(log3));
    const ImageReadResult img = ReadImage(shot.string());
    if (!img.IsUsable()) {
      problem(true, img.message);
      return out;
    }
    problem(img.image.width != 1400 || img.image.height != height,
            "screenshot " + std::to_string(img.image.width) + " x " + std::to_string(img.image.height));
    for (std::size_t i = 0; i < f.size(); ++i) {
      const int x0 = static_cast<int>(f[i]["x"].get<double>()), y0 = static_cast<int>(f[i]["y"].get<double>());
      const int x1 = std::min(img.image.width, x0 + static_cast<int>(f[i]["w"].get<double>()));
      const int y1 = std::min(img.image.height, y0 + static_cast<int>(f[i]["h"].get<double>()));
      int ink = 0, total = 0;
      for (int y = std::max(0, y0); y < y1; ++y)
        for (int x = std::max(0, x0); x < x1; ++x, ++total) ink += img.image(x, y) < 200;
      // Axes, ticks and labels alone are about 1 %; the marks add to it.
      problem(ink <= total / 100, "plot " + std::to_string(i) + " (" + f[i]["kind"].get<std::string>() + ") looks blank");
    }
    out.screenshot = shot;
    return out;
  }

  std::string chromium_;
  fs::path dir_;
  int runs_ = 0;
};

TEST_F(ReportInBrowser, DemoPageAndMonteCarloPage) {
  const fs::path demo = dir_ / "demo";
  ASSERT_EQ(Shell(std::string(EYEINHAND_CLI) + " demo --out " + demo.string() + " >/dev/null 2>&1"), 0);
  const PageCheck d = CheckPage(demo / "report.html", "demo");
  EXPECT_EQ(d.problems, std::vector<std::string>{});
  if (const char* keep = std::getenv("EYEINHAND_REPORT_SCREENSHOT"); keep && *keep && !d.screenshot.empty())
    fs::copy_file(d.screenshot, keep, fs::copy_options::overwrite_existing);

  const fs::path sim = dir_ / "sim.json", page = dir_ / "sim.html";
  ASSERT_EQ(Shell(std::string(EYEINHAND_CLI) + " simulate --table 3.1 --trials 40 --format json >" + sim.string() +
                  " 2>/dev/null"),
            0);
  ASSERT_EQ(Shell(std::string(EYEINHAND_CLI) + " report " + sim.string() + " --out " + page.string() + " 2>/dev/null"),
            0);
  EXPECT_EQ(CheckPage(page, "simulate").problems, std::vector<std::string>{});
}

// The checks catch what they look for: a calibration page with a blocked load, a mark moved out
// of its plot and an empty plot added.
TEST_F(ReportInBrowser, BrokenPageIsCaught) {
  const fs::path demo = dir_ / "demo";
  ASSERT_EQ(Shell(std::string(EYEINHAND_CLI) + " demo --out " + demo.string() + " >/dev/null 2>&1"), 0);
  const fs::path page = dir_ / "broken.html";
  ASSERT_EQ(Shell(std::string(EYEINHAND_CLI) + " report " + (demo / "RESULT.json").string() + " --out " + page.string() +
                  " 2>/dev/null"),
            0);
  std::string html = ReadFile(page);
  html.insert(html.find("<body>") + 6, "<img src=\"http://127.0.0.1:9/x.png\" alt=\"\">");
  const std::string dot = "<circle class=\"mark\" cx=\"";
  ASSERT_NE(html.find(dot), std::string::npos);
  html.replace(html.find(dot), dot.size(), dot + "-9");
  html.insert(html.rfind("</body>"), "<figure class=\"plot\" data-plot=\"blank\" data-marks=\"0\"><svg width=\"300\" "
                                     "height=\"200\"></svg><figcaption>x</figcaption></figure>");
  std::ofstream(page, std::ios::binary) << html;
  const std::vector<std::string> problems = CheckPage(page, "broken").problems;
  auto found = [&](const std::string& what) {
    for (const std::string& p : problems)
      if (p.find(what) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(found("console: ")) << ::testing::PrintToString(problems);
  EXPECT_TRUE(found("marks outside the plot")) << ::testing::PrintToString(problems);
  EXPECT_TRUE(found("(blank): no marks")) << ::testing::PrintToString(problems);
  EXPECT_TRUE(found("(blank) looks blank")) << ::testing::PrintToString(problems);
}

}  // namespace
}  // namespace eyeinhand
