// metrack-studio: the GUI entry point. Thin: builds the shell (workspaces
// Live, Characterize, Calibrate and Review), starts the default source (the simulated rig) and
// runs the event loop.
//   --no-start   open without starting the simulated rig
//   --tile       show every live view at once (View > Tile all live views)
//   --stats FILE once a minute: RSS, CPU time, QObject and timer counts (soaks)
//   --help, --version  answered without a display (no QApplication is made)
#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>

#include <cstring>
#include <memory>

#include "io/device/portaudio_backend.h"
#include "io/version.h"
#include "ui/live/live_workspace.h"
#include "ui/shell/shell_window.h"
#include "ui/shell/soak_stats.h"

namespace {

void set_identity() {
  QCoreApplication::setApplicationName("metrack-studio");
  QCoreApplication::setOrganizationName("metrack");
  // --version: "metrack-studio 0.2.0 (git 365d5d6-dirty)" (io/version.h).
  QCoreApplication::setApplicationVersion(QString::fromUtf8(metrack::io::version_string()));
}

struct Options {
  QCommandLineOption no_start{"no-start", "Do not start the simulated rig at launch."};
  QCommandLineOption tile{"tile", "Show every live view at once."};
  QCommandLineOption stats{"stats",
                           "Append the studio's memory, CPU time, object and timer counts to "
                           "<file> once a minute (soak tests; the file must not exist).",
                           "file"};
  QCommandLineOption help;
  QCommandLineOption version;
  explicit Options(QCommandLineParser& args)
      : help(args.addHelpOption()), version(args.addVersionOption()) {
    args.setApplicationDescription(
        "metrack-studio: operate a magnetoelectric distance-tracking rig live");
    args.addOption(no_start);
    args.addOption(tile);
    args.addOption(stats);
  }
};

// QApplication needs a display (or QT_QPA_PLATFORM): --help and --version
// (help2man runs them at build time) are answered with a QCoreApplication.
bool asks_help_or_version(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strcmp(a, "--") == 0) break;
    for (const char* o : {"-h", "-?", "--help", "--help-all", "-v", "--version"})
      if (std::strcmp(a, o) == 0) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  // The studio links PortAudio (its device picker lists the interfaces): its
  // sources open them with the same code, not through the plugin.
  metrack::io::use_portaudio_backend(metrack::io::linked_portaudio_backend());
  if (asks_help_or_version(argc, argv)) {
    QCoreApplication core(argc, argv);
    set_identity();
    QCommandLineParser args;
    const Options options(args);
    // parse, not process: Qt's GUI options (-platform ...) are no error here.
    args.parse(QCoreApplication::arguments());
    if (args.isSet(options.version)) args.showVersion();  // exits
    args.showHelp();                                      // exits
  }
  QApplication app(argc, argv);
  set_identity();
  // The desktop entry and AppStream id (packaging/desktop/): Wayland compositors
  // match the window to the entry's name and icon by it.
  QGuiApplication::setDesktopFileName("io.github.metrack.Studio");
  QCommandLineParser args;
  const Options options(args);
  args.process(app);
  metrack::ui::ShellWindow window;
  window.show();
  if (args.isSet(options.tile)) window.live()->tileViews();
  std::unique_ptr<metrack::ui::SoakStats> stats;
  if (args.isSet(options.stats)) {
    stats = std::make_unique<metrack::ui::SoakStats>(args.value(options.stats), 60'000);
    if (!stats->ok()) return 2;
  }
  // The simulated rig starts when the Live workspace is the one shown.
  if (!args.isSet(options.no_start) && window.currentIndex() == metrack::ui::ShellWindow::kLive)
    window.live()->start();
  return QApplication::exec();
}
