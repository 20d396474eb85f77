#pragma once
// GUI tests: processes Qt events until a condition holds or a timeout passes.
#include <QElapsedTimer>
#include <QTest>

namespace metrack::test {

template <typename Pred>
bool wait_until(Pred pred, int timeout_ms) {
  QElapsedTimer t;
  t.start();
  while (!pred()) {
    if (t.elapsed() > timeout_ms) return false;
    QTest::qWait(20);
  }
  return true;
}

}  // namespace metrack::test
