// What Vergence's OpenXR code shares (runtime/xr/): the structs' initialisation, the errors
// a user reads, and quieting the loader's own log while it loads the runtime.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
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
// An enum value's reflected name as Vergence prints it: lower case, without the type's prefix
// ("XR_SESSION_STATE_FOCUSED", "XR_SESSION_STATE_" -> "focused").
std::string enum_name(std::string_view full, std::string_view prefix);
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

// OpenXR's two-call idiom (specification 2.11, "Buffer Size Parameters"): the count first,
// then that many elements. `call(capacity, count, data)` is the enumeration with its other
// arguments bound; elements start as `blank` (typed structs need their type set). `name` is
// the function's, for the error.
template <class T, class Call>
Result<std::vector<T>> enumerate(const char* name, Call call, const T& blank = T{}) {
    std::uint32_t n = 0;
    if (XrResult r = call(0u, &n, static_cast<T*>(nullptr)); XR_FAILED(r)) return xr_error(name, r);
    std::vector<T> items(n, blank);
    if (XrResult r = call(n, &n, items.data()); XR_FAILED(r)) return xr_error(name, r);
    items.resize(n);
    return items;
}

// An instance of the active runtime with these extensions (each must be offered: with any,
// the runtime's list is asked for first), for `application_name`; destroyed with the object.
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
