"""open_link / parse_link_url: which transport each URL names, and bad URLs refused by name."""
import pytest

from firmware_iface.links import LinkOpenError, open_link, parse_link_url

GOOD_URLS = [
    # url,                          kind,           host,        port,  device,             baud
    ("udpin:0.0.0.0:14560",         "udpin",        "0.0.0.0",   14560, "",                 0),
    ("udp:127.0.0.1:14560",         "udpin",        "127.0.0.1", 14560, "",                 0),
    ("udpin:127.0.0.1:0",           "udpin",        "127.0.0.1", 0,     "",                 0),
    ("udpout:localhost:14550",      "udpout",       "localhost", 14550, "",                 0),
    ("tcp:127.0.0.1:5760",          "tcp",          "127.0.0.1", 5760,  "",                 0),
    ("tcpin:0.0.0.0:5760",          "tcpin",        "0.0.0.0",   5760,  "",                 0),
    ("udpin:[::1]:14560",           "udpin",        "::1",       14560, "",                 0),
    ("/dev/ttyUSB0,115200",         "serial",       "",          0,     "/dev/ttyUSB0",     115200),
    ("/dev/pts/5,57600",            "serial",       "",          0,     "/dev/pts/5",       57600),
    ("loop://",                     "pyserial_url", "",          0,     "loop://",          115200),
    ("loop://,9600",                "pyserial_url", "",          0,     "loop://",          9600),
    ("spy://loop://?file=/dev/null", "pyserial_url", "",         0,     "spy://loop://?file=/dev/null", 115200),
]


@pytest.mark.parametrize("url, kind, host, port, device, baud", GOOD_URLS)
def test_each_url_form_names_its_transport(url, kind, host, port, device, baud):
    spec = parse_link_url(url)
    assert (spec.kind, spec.host, spec.port, spec.device, spec.baud) == (kind, host, port, device, baud)


BAD_URLS = [
    "",
    "   ",
    "udpin:",
    "udpin:14560",
    "udpin:host:notaport",
    "udpin:host:70000",
    "udpout:127.0.0.1:0",          # a destination port cannot be 0
    "tcp:127.0.0.1:-1",
    "/dev/ttyUSB0",                # serial needs its baud rate
    "/dev/ttyUSB0,fast",
    "/dev/ttyUSB0,0",
    "/dev/ttyUSB0,115200,8N1",
    "nosuchscheme://thing",
    "serial:/dev/ttyUSB0",
    "mem:",
    "bogus",
]


@pytest.mark.parametrize("url", BAD_URLS)
def test_bad_url_is_a_value_error_naming_it(url):
    with pytest.raises(ValueError) as excinfo:
        open_link(url)
    assert repr(url.strip()) in str(excinfo.value) or repr(url) in str(excinfo.value)


def test_wellformed_url_to_a_missing_device_is_an_open_error_naming_it():
    with pytest.raises(LinkOpenError) as excinfo:
        open_link("/dev/this-tty-does-not-exist,115200")
    assert "/dev/this-tty-does-not-exist" in str(excinfo.value)


def test_tcp_client_with_no_server_is_an_open_error_naming_it(unused_tcp_port):
    url = f"tcp:127.0.0.1:{unused_tcp_port}"
    with pytest.raises(LinkOpenError) as excinfo:
        open_link(url)
    assert url in str(excinfo.value)


@pytest.fixture
def unused_tcp_port():
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]
