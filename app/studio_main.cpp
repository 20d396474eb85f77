// metrack-studio: the GUI entry point. Thin: builds the shell (workspaces
// Live and Characterize), starts the default source (the simulated rig) and
// runs the event loop.
//   --no-start   open without starting the simulated rig
//   --tile       show every live view at once (View > Tile all live views)
#include <QApplication>
#include <QCommandLineParser>

#include "ui/main_window.h"
#include "ui/shell/shell_window.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName("metrack-studio");
  QApplication::setOrganizationName("metrack");
  QCommandLineParser args;
  args.setApplicationDescription(
      "metrack-studio: operate a magnetoelectric distance-tracking rig live");
  args.addHelpOption();
  QCommandLineOption no_start("no-start", "Do not start the simulated rig at launch.");
  QCommandLineOption tile("tile", "Show every live view at once.");
  args.addOption(no_start);
  args.addOption(tile);
  args.process(app);
  metrack::ui::ShellWindow window;
  window.show();
  if (args.isSet(tile)) window.live()->tileViews();
  // The simulated rig starts when the Live workspace is the one shown.
  if (!args.isSet(no_start) && window.currentIndex() == metrack::ui::ShellWindow::kLive)
    window.live()->start();
  return QApplication::exec();
}
