#pragma once
// A workspace of metrack-studio's shell (ui/shell/shell_window.h): one of the
// jobs a lab does with the rig (operate an experiment live, characterize a
// sensor, calibrate the rig, review a session), each a QMainWindow of its own with
// its own docks, toolbar, status bar and saved layout, over the acquisition
// and job classes below ui/ that its CLI twin uses too.
//
// Only one workspace acquires at a time: before showing another, the shell
// asks the current one whether it acquires or records, asks the user when it
// records, and stops it.
#include <QList>
#include <QMenu>
#include <QString>

namespace metrack::ui {

class Workspace {
 public:
  virtual ~Workspace() = default;
  virtual QString workspaceTitle() const = 0;
  virtual bool acquiring() const = 0;      // a source runs (noise or carriers on)
  virtual bool recordingData() const = 0;  // ... and a file is being recorded
  // Stops the source (and closes its recording), blocking until done.
  virtual void stopAcquisition() = 0;
  // The menus the shell shows while this workspace is current.
  virtual QList<QMenu*> workspaceMenus() const = 0;
};

}  // namespace metrack::ui
