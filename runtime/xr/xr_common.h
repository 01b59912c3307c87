// What Vergence's OpenXR code shares (runtime/xr/): the structs' initialisation, the errors
// a user reads, and quieting the loader's own log while it loads the runtime.
#pragma once

#include <string>
#include <vector>

#include <openxr/openxr.h>

#include "base/result.h"

namespace vergence::runtime::xr {

// An OpenXR struct zeroed, its type set (the -Wextra-clean form of `T{XR_TYPE_...}`).
template <class T>
T typed(XrStructureType type) {
    T s{};
    s.type = type;
    return s;
}

std::string result_name(XrResult r);
// The error for a failed call: what failed, and what to do about it (no runtime: where the
// loader looked; no headset: connect it).
Error xr_error(const char* call, XrResult r);

// The loader logs its own errors to stderr ("Error [GENERAL | ...]") before returning them;
// Vergence says what went wrong in one line of its own, so while the loader finds and loads
// the runtime its stderr goes to /dev/null, unless XR_LOADER_DEBUG asks for its log.
class QuietLoader {
public:
    QuietLoader();
    ~QuietLoader() { restore(); }
    QuietLoader(const QuietLoader&) = delete;
    QuietLoader& operator=(const QuietLoader&) = delete;

private:
    void restore();
    int saved_ = -1;
};

// An instance of the active runtime with these extensions (each must be offered), for
// `application_name`; destroyed with the object.
class Instance {
public:
    static Result<Instance> create(const std::string& application_name, const std::vector<const char*>& extensions);
    Instance() = default;
    Instance(Instance&& o) noexcept : handle_(o.handle_) { o.handle_ = XR_NULL_HANDLE; }
    Instance& operator=(Instance&& o) noexcept;
    ~Instance();
    XrInstance get() const { return handle_; }
    // An extension's function into `out`, or an error naming it.
    template <class Pfn>
    Status function(const char* name, Pfn& out) const {
        PFN_xrVoidFunction f = nullptr;
        if (XrResult r = xrGetInstanceProcAddr(handle_, name, &f); XR_FAILED(r) || !f) return xr_error(name, r);
        out = reinterpret_cast<Pfn>(f);
        return {};
    }

private:
    XrInstance handle_ = XR_NULL_HANDLE;
};

// The instance extensions on offer (the loader's own included).
Result<std::vector<std::string>> instance_extensions();

}  // namespace vergence::runtime::xr
