// metrack-studio: the GUI entry point. Thin: builds the main window, starts
// the default source (the simulated rig) and runs the event loop.
#include <QApplication>

#include "ui/main_window.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setApplicationName("metrack-studio");
  QApplication::setOrganizationName("metrack");
  metrack::ui::MainWindow window;
  window.show();
  window.start();
  return QApplication::exec();
}
