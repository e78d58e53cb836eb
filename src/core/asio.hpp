// The one place the project includes Boost.Asio. Boost 1.74's awaitable.hpp uses
// std::exchange without including <utility>, which g++ 12 in C++20 mode rejects.
#pragma once

#include <utility>

#include <boost/asio.hpp>

namespace imucal {
namespace asio = boost::asio;
// What Asio's operations and handlers report errors in.
using asio_error_code = boost::system::error_code;
}  // namespace imucal
