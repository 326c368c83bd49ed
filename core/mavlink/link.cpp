#include "mavlink/link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>

namespace parallax::mavlink {
namespace {

std::string errnoText() { return std::strerror(errno); }

/// Owns a file descriptor.
class Fd {
public:
    explicit Fd(int fd = -1) : m_fd(fd) {}
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() {
        if (m_fd >= 0) ::close(m_fd);
    }
    int get() const { return m_fd; }

private:
    int m_fd;
};

Result<std::vector<std::uint8_t>> readAvailable(int fd, int timeoutMs, bool datagram) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, timeoutMs);
    if (n < 0) return errno == EINTR ? Result<std::vector<std::uint8_t>>(std::vector<std::uint8_t>{}) : Status::error("poll: " + errnoText());
    if (n == 0) return std::vector<std::uint8_t>{};
    std::vector<std::uint8_t> buf(datagram ? 65536 : 4096);
    const ssize_t got = datagram ? ::recv(fd, buf.data(), buf.size(), 0) : ::read(fd, buf.data(), buf.size());
    if (got < 0) {
        // A UDP peer that is not listening yet shows up as ECONNREFUSED on connected sockets: not fatal.
        if (errno == EAGAIN || errno == EINTR || errno == ECONNREFUSED) return std::vector<std::uint8_t>{};
        return Status::error("read: " + errnoText());
    }
    buf.resize(static_cast<std::size_t>(got));
    return buf;
}

class UdpLink : public Link {
public:
    UdpLink(int fd, std::string uri) : m_fd(fd), m_uri(std::move(uri)) {}
    Status send(const std::vector<std::uint8_t>& bytes) override {
        if (::send(m_fd.get(), bytes.data(), bytes.size(), 0) < 0 && errno != ECONNREFUSED)
            return Status::error(m_uri + ": send: " + errnoText());
        return Status::ok();
    }
    Result<std::vector<std::uint8_t>> receive(int timeoutMs) override { return readAvailable(m_fd.get(), timeoutMs, true); }
    std::string describe() const override { return m_uri; }

private:
    Fd m_fd;
    std::string m_uri;
};

/// A bound UDP socket: datagrams from anyone; send() answers the last sender.
class UdpListener : public Link {
public:
    UdpListener(int fd, std::string uri) : m_fd(fd), m_uri(std::move(uri)) {}
    Status send(const std::vector<std::uint8_t>& bytes) override {
        sockaddr_storage peer{};
        socklen_t length = 0;
        {
            std::lock_guard lock(m_peerMutex);
            peer = m_peer;
            length = m_peerLength;
        }
        if (length == 0) return Status::error(m_uri + ": nobody has sent anything yet to answer");
        if (::sendto(m_fd.get(), bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&peer), length) < 0)
            return Status::error(m_uri + ": send: " + errnoText());
        return Status::ok();
    }
    Result<std::vector<std::uint8_t>> receive(int timeoutMs) override {
        pollfd p{m_fd.get(), POLLIN, 0};
        const int n = ::poll(&p, 1, timeoutMs);
        if (n < 0) return errno == EINTR ? Result<std::vector<std::uint8_t>>(std::vector<std::uint8_t>{}) : Status::error("poll: " + errnoText());
        if (n == 0) return std::vector<std::uint8_t>{};
        std::vector<std::uint8_t> buf(65536);
        sockaddr_storage from{};
        socklen_t fromLength = sizeof(from);
        const ssize_t got = ::recvfrom(m_fd.get(), buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &fromLength);
        if (got < 0) {
            if (errno == EAGAIN || errno == EINTR) return std::vector<std::uint8_t>{};
            return Status::error(m_uri + ": receive: " + errnoText());
        }
        {
            std::lock_guard lock(m_peerMutex);  // the last sender is who send() answers
            m_peer = from;
            m_peerLength = fromLength;
        }
        buf.resize(static_cast<std::size_t>(got));
        return buf;
    }
    std::string describe() const override { return m_uri; }

private:
    Fd m_fd;
    std::string m_uri;
    std::mutex m_peerMutex;
    sockaddr_storage m_peer{};
    socklen_t m_peerLength = 0;
};

class SerialLink : public Link {
public:
    SerialLink(int fd, std::string uri) : m_fd(fd), m_uri(std::move(uri)) {}
    Status send(const std::vector<std::uint8_t>& bytes) override {
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(m_fd.get(), bytes.data() + done, bytes.size() - done);
            if (n < 0) {
                if (errno == EINTR || errno == EAGAIN) continue;
                return Status::error(m_uri + ": write: " + errnoText());
            }
            done += static_cast<std::size_t>(n);
        }
        return Status::ok();
    }
    Result<std::vector<std::uint8_t>> receive(int timeoutMs) override { return readAvailable(m_fd.get(), timeoutMs, false); }
    std::string describe() const override { return m_uri; }

private:
    Fd m_fd;
    std::string m_uri;
};

speed_t baudConstant(int baud) {
    switch (baud) {
        case 9600: return B9600;
        case 19200: return B19200;
        case 38400: return B38400;
        case 57600: return B57600;
        case 115200: return B115200;
        case 230400: return B230400;
        case 460800: return B460800;
        case 921600: return B921600;
        default: return 0;
    }
}

/// A UDP socket for HOST:PORT: connected to it (a sender: the peer fixed, an ephemeral local port) or bound to it (a
/// listener). Returns the descriptor.
Result<int> udpSocket(const std::string& uri, const LinkAddress& a, bool listen) {
    const std::string host = a.host, port = std::to_string(a.port);
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = listen ? AI_PASSIVE : 0;
    addrinfo* found = nullptr;
    if (const int e = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found); e != 0)
        return Status::error(uri + ": cannot resolve " + host + ":" + port + ": " + gai_strerror(e));
    const int fd = ::socket(found->ai_family, found->ai_socktype | SOCK_CLOEXEC, found->ai_protocol);
    if (fd < 0) {
        ::freeaddrinfo(found);
        return Status::error(uri + ": socket: " + errnoText());
    }
    const int rc = listen ? ::bind(fd, found->ai_addr, found->ai_addrlen) : ::connect(fd, found->ai_addr, found->ai_addrlen);
    ::freeaddrinfo(found);
    if (rc < 0) {
        const std::string why = errnoText();
        ::close(fd);
        return Status::error(uri + (listen ? ": cannot listen on " + host + ":" + port + ": " : ": connect: ") + why);
    }
    return fd;
}

Result<std::unique_ptr<Link>> openUdp(const std::string& uri, const LinkAddress& a) {
    auto fd = udpSocket(uri, a, false);
    if (!fd) return fd.status();
    return std::unique_ptr<Link>(std::make_unique<UdpLink>(*fd, uri));
}

Result<std::unique_ptr<Link>> bindUdp(const std::string& uri, const LinkAddress& a) {
    auto fd = udpSocket(uri, a, true);
    if (!fd) return fd.status();
    return std::unique_ptr<Link>(std::make_unique<UdpListener>(*fd, uri));
}

Result<std::unique_ptr<Link>> openSerial(const std::string& uri, const LinkAddress& a) {
    const std::string device = a.device;
    const speed_t speed = baudConstant(a.baud);
    // O_NONBLOCK: a tty without carrier (CLOCAL not yet set) would block open() forever; cleared once configured.
    const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) return Status::error(uri + ": cannot open " + device + ": " + errnoText());
    termios tio{};
    if (::tcgetattr(fd, &tio) != 0) {
        const std::string why = errnoText();
        ::close(fd);
        return Status::error(uri + ": " + device + " is not a serial port: " + why);
    }
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, speed);
    ::cfsetospeed(&tio, speed);
    tio.c_cflag |= CLOCAL | CREAD;
    if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
        const std::string why = errnoText();
        ::close(fd);
        return Status::error(uri + ": cannot configure " + device + ": " + why);
    }
    if (const int flags = ::fcntl(fd, F_GETFL); flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
        const std::string why = errnoText();
        ::close(fd);
        return Status::error(uri + ": cannot configure " + device + ": " + why);
    }
    return std::unique_ptr<Link>(std::make_unique<SerialLink>(fd, uri));
}

}  // namespace

Result<LinkAddress> parseLinkUri(const std::string& uri) {
    auto digits = [](const std::string& t, std::size_t most) {
        return !t.empty() && t.size() <= most && t.find_first_not_of("0123456789") == std::string::npos;
    };
    LinkAddress a;
    if (uri.rfind("udp:", 0) == 0) {
        const std::string rest = uri.substr(4);
        const auto colon = rest.rfind(':');
        if (colon == std::string::npos || colon == 0) return Status::error(uri + ": expected udp:HOST:PORT");
        const std::string port = rest.substr(colon + 1);
        a.kind = LinkAddress::Kind::Udp;
        a.host = rest.substr(0, colon);
        a.port = digits(port, 5) ? std::stoi(port) : 0;
        if (a.port < 1 || a.port > 65535) return Status::error(uri + ": port '" + port + "' is not a UDP port (1..65535)");
        return a;
    }
    if (uri.rfind("serial:", 0) == 0) {
        const std::string rest = uri.substr(7);
        const auto colon = rest.rfind(':');
        if (colon == std::string::npos || colon == 0) return Status::error(uri + ": expected serial:/dev/ttyX:BAUD");
        const std::string baud = rest.substr(colon + 1);
        a.kind = LinkAddress::Kind::Serial;
        a.device = rest.substr(0, colon);
        a.baud = digits(baud, 7) ? std::stoi(baud) : 0;
        if (baudConstant(a.baud) == 0) return Status::error(uri + ": unsupported baud rate '" + baud + "' (9600 .. 921600)");
        return a;
    }
    return Status::error("'" + uri + "': unknown MAVLink link (udp:HOST:PORT or serial:/dev/ttyX:BAUD)");
}

Result<std::unique_ptr<Link>> openLink(const std::string& uri) {
    auto address = parseLinkUri(uri);
    if (!address) return address.status();
    return address->kind == LinkAddress::Kind::Udp ? openUdp(uri, *address) : openSerial(uri, *address);
}

Result<std::unique_ptr<Link>> openListener(const std::string& uri) {
    auto address = parseLinkUri(uri);
    if (!address) return address.status();
    return address->kind == LinkAddress::Kind::Udp ? bindUdp(uri, *address) : openSerial(uri, *address);
}

}  // namespace parallax::mavlink
