"""The three links to a stock EV3: Wi-Fi (TCP), Bluetooth (RFCOMM) and USB (HID).

Each carries whole direct-command messages (``hardware.directcmd``): ``send(message)``
and ``receive(timeout_s)``. Wi-Fi and Bluetooth are byte streams, so a reply is read
as its 2-byte length and then exactly that many bytes; USB carries one message per
1024-byte HID report. Only the standard library is needed, except for USB (hidapi,
``pip install 'brickrl[ev3]'``).

Wi-Fi: the brick listens on TCP port 5555 and takes commands only after an unlock
request ``GET /target?sn=SERIAL VMTP1.0`` + ``Protocol: EV3``, which it answers with
``Accept:EV340`` (LEGO's EV3 Communication Developer Kit; the same bytes in
MonoBrick, ev3-dc and others). The brick also announces itself by UDP broadcast on
port 3015; several clients connect without listening for it, and report that the
serial number is not checked, so none is needed here (unverified on a brick).
"""

import socket
import struct

WIFI_PORT = 5555
UNLOCK = b"GET /target?sn=001653000000 VMTP1.0\nProtocol: EV3"
ACCEPT = b"Accept:EV340"
USB_VENDOR, USB_PRODUCT = 0x0694, 0x0005  # LEGO Group, EV3
USB_REPORT = 1024
INSTALL_USB = "USB needs hidapi: pip install 'brickrl[ev3]'"


class StreamLink:
    """A socket carrying length-prefixed messages (Wi-Fi and Bluetooth)."""

    name = "stream"

    def __init__(self):
        self._sock = None

    def is_open(self):
        return self._sock is not None

    def open(self, timeout_s):
        self.close()
        self._sock = self._connect(timeout_s)

    def close(self):
        if self._sock is not None:
            self._sock.close()
        self._sock = None

    def send(self, message):
        self._sock.sendall(message)

    def receive(self, timeout_s):
        self._sock.settimeout(timeout_s)
        head = self._read(2)
        return head + self._read(struct.unpack("<H", head)[0])

    def _read(self, n):
        data = b""
        while len(data) < n:
            chunk = self._sock.recv(n - len(data))
            if not chunk:
                raise ConnectionError("the EV3 closed the {} link".format(self.name))
            data += chunk
        return data


class WifiLink(StreamLink):
    """TCP to ``host``:``port`` with the EV3's unlock handshake."""

    name = "Wi-Fi"

    def __init__(self, host, port=WIFI_PORT):
        StreamLink.__init__(self)
        self.host, self.port = host, port

    def _connect(self, timeout_s):
        try:
            sock = socket.create_connection((self.host, self.port), timeout=timeout_s)
        except OSError as e:
            raise ConnectionError("cannot reach the EV3 at {}:{}: {}".format(self.host, self.port, e)) from None
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            sock.sendall(UNLOCK)
            reply = b""
            while b"\r\n\r\n" not in reply and len(reply) < 64:
                chunk = sock.recv(64)
                if not chunk:
                    break
                reply += chunk
        except OSError as e:
            sock.close()
            raise ConnectionError("the EV3 at {}:{} did not answer the unlock request: {}".format(
                self.host, self.port, e)) from None
        if not reply.startswith(ACCEPT):
            sock.close()
            raise ConnectionError("{}:{} is not an EV3 taking direct commands (it answered {!r})".format(
                self.host, self.port, reply[:32]))
        return sock


class BluetoothLink(StreamLink):
    """RFCOMM channel 1 to the paired brick ``mac`` (Python's Bluetooth sockets: Linux;
    recent Windows builds are said to have them; macOS has none)."""

    name = "Bluetooth"

    def __init__(self, mac):
        StreamLink.__init__(self)
        self.mac = mac

    def _connect(self, timeout_s):
        if not hasattr(socket, "AF_BLUETOOTH"):
            raise RuntimeError("this Python has no Bluetooth sockets (Linux has them); use ev3:usb or "
                               "ev3:wifi:HOST")
        sock = socket.socket(socket.AF_BLUETOOTH, socket.SOCK_STREAM, socket.BTPROTO_RFCOMM)
        sock.settimeout(timeout_s)
        try:
            sock.connect((self.mac, 1))
        except OSError as e:
            sock.close()
            raise ConnectionError("cannot reach the EV3 {} over Bluetooth (paired, Bluetooth on?): {}".format(
                self.mac, e)) from None
        return sock


class UsbLink:
    """The EV3's USB HID interface through hidapi, or an injected ``device`` (tests)."""

    name = "USB"

    def __init__(self, device=None):
        self._injected = device
        self._device = None

    def is_open(self):
        return self._device is not None

    def open(self, timeout_s):
        self.close()
        if self._injected is not None:
            self._device = self._injected
            return
        try:
            import hid
        except ImportError:
            raise RuntimeError(INSTALL_USB) from None
        device = hid.device()
        try:
            device.open(USB_VENDOR, USB_PRODUCT)
        except OSError as e:
            raise ConnectionError("no EV3 on USB (connected, switched on, allowed by a udev rule?): {}".format(
                e)) from None
        self._device = device

    def close(self):
        if self._device is not None and self._injected is None:
            self._device.close()
        self._device = None

    def send(self, message):
        # Report ID 0 (the EV3 has no numbered reports), then the message padded to a report.
        self._device.write(b"\x00" + message + bytes(USB_REPORT - len(message)))

    def receive(self, timeout_s):
        report = bytes(self._device.read(USB_REPORT, int(timeout_s * 1000)))
        if len(report) < 2:
            raise TimeoutError("no reply from the EV3 over USB within {:.1f} s".format(timeout_s))
        return report[:2 + struct.unpack("<H", report[:2])[0]]


def parse(spec):
    """The link of an ``ev3:usb``, ``ev3:bt:MAC`` or ``ev3:wifi:HOST[:PORT]`` spec."""
    usage = "robot must be ev3:usb, ev3:bt:MAC or ev3:wifi:HOST[:PORT], got {!r}".format(spec)
    parts = spec.split(":")
    kind = parts[1] if len(parts) > 1 else ""
    if kind == "usb" and len(parts) == 2:
        return UsbLink()
    if kind == "bt" and len(parts) == 8 and all(len(p) == 2 for p in parts[2:]):
        try:
            [int(p, 16) for p in parts[2:]]
        except ValueError:
            raise ValueError(usage) from None
        return BluetoothLink(":".join(parts[2:]).upper())
    if kind == "wifi" and len(parts) in (3, 4) and parts[2]:
        if len(parts) == 4 and not (parts[3].isdigit() and 0 < int(parts[3]) < 65536):
            raise ValueError(usage)
        return WifiLink(parts[2], int(parts[3]) if len(parts) == 4 else WIFI_PORT)
    raise ValueError(usage)
