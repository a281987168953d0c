#pragma once
// [report] self-contained HTML reports (stub; see issue #9).
namespace tagforge::report {}
