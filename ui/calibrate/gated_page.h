#pragma once
// A wizard page whose Next button follows a predicate (QWizardPage::isComplete)
// and whose leaving can be refused (validatePage), so that the calibration
// wizard's pages keep their logic in the workspace that owns the state.
#include <functional>
#include <utility>

#include <QWizardPage>

namespace metrack::ui {

class GatedPage : public QWizardPage {
 public:
  using QWizardPage::QWizardPage;
  void setComplete(std::function<bool()> f) { complete_ = std::move(f); }
  void setValidate(std::function<bool()> f) { validate_ = std::move(f); }
  void setOnEnter(std::function<void()> f) { enter_ = std::move(f); }
  bool isComplete() const override { return complete_ ? complete_() : true; }
  bool validatePage() override { return validate_ ? validate_() : true; }
  void initializePage() override {
    if (enter_) enter_();
  }
  // Re-evaluates isComplete() (Next enabled or not).
  void changed() { emit completeChanged(); }

 private:
  std::function<bool()> complete_, validate_;
  std::function<void()> enter_;
};

}  // namespace metrack::ui
