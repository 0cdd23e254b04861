// Translates the kernel's typed errors (aeroqp/errors.hpp) into the classes of aeroqp.errors.
#include "aeroqp/errors.hpp"
#include "bindings.hpp"

namespace aeroqp::bindings {

void bind_errors(py::module_& m) {
  (void)m;
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    auto raise = [](const char* cls, const char* msg) {
      py::object type = py::module_::import("aeroqp.errors").attr(cls);
      PyErr_SetObject(type.ptr(), py::str(msg).ptr());
    };
    try {
      std::rethrow_exception(p);
    } catch (const ShapeError& e) {
      raise("ShapeError", e.what());
    } catch (const NonFiniteError& e) {
      raise("NonFiniteError", e.what());
    } catch (const BoundsError& e) {
      raise("BoundsError", e.what());
    } catch (const EmptyLevelError& e) {
      raise("EmptyLevelError", e.what());
    } catch (const UnknownNameError& e) {
      raise("UnknownNameError", e.what());
    } catch (const ModelError& e) {
      raise("ModelError", e.what());
    }
  });
}

}  // namespace aeroqp::bindings
