#pragma once
// Early returns on errors (base/result.hpp): the project's one set of macros for them (no
// library or service defines its own; some code still writes such a return out by hand):
//
//   LDST_RETURN_IF_ERROR(WriteHeader(file));                      // a Status
//   LDST_ASSIGN_OR_RETURN(auto topic, bus::Topic<T>::Create(p));  // a Result<T>: declares topic
//   LDST_ASSIGN_OR_RETURN(config.port, ParsePort(text));          // ... or assigns to an lvalue
//   LDST_EMPLACE_OR_RETURN(reader_, bus::Reader<T>::Create(p, t));  // ... into a std::optional
//
// Each returns the error's Status from the enclosing function, which must return Status or a
// Result<U>. Macros because a function cannot return from its caller.

#include <utility>

#include "base/result.hpp"

#define LDST_STATUS_CONCAT_INNER_(a, b) a##b
#define LDST_STATUS_CONCAT_(a, b) LDST_STATUS_CONCAT_INNER_(a, b)
#define LDST_STATUS_TEMP_ LDST_STATUS_CONCAT_(ldst_status_temp_, __COUNTER__)

#define LDST_RETURN_IF_ERROR(expr) LDST_RETURN_IF_ERROR_IMPL_(LDST_STATUS_TEMP_, expr)
#define LDST_RETURN_IF_ERROR_IMPL_(status, expr)                     \
  do {                                                               \
    if (::ldst::Status status = (expr); !status.ok()) return status; \
  } while (false)

#define LDST_ASSIGN_OR_RETURN(lhs, expr) LDST_ASSIGN_OR_RETURN_IMPL_(LDST_STATUS_TEMP_, lhs, expr)
#define LDST_ASSIGN_OR_RETURN_IMPL_(result, lhs, expr) \
  auto result = (expr);                                \
  if (!result.ok()) return result.status();            \
  lhs = std::move(result).value()

#define LDST_EMPLACE_OR_RETURN(optional, expr) \
  LDST_EMPLACE_OR_RETURN_IMPL_(LDST_STATUS_TEMP_, optional, expr)
#define LDST_EMPLACE_OR_RETURN_IMPL_(result, optional, expr) \
  do {                                                       \
    auto result = (expr);                                    \
    if (!result.ok()) return result.status();                \
    (optional).emplace(std::move(result).value());           \
  } while (false)
