// Starts LCM's spy (lcm.spy.Spy) in this JVM and reads its window through Swing's accessibility
// tree, as a screen reader would: passes when a row of the channel table names the channel and
// the decoded type, e.g. "panda/ARM_STATE | arm_msgs.arm_state_t | ...". The spy shows the type
// only when a class on the class path has the payload's fingerprint (else "?? <fingerprint>"),
// so the row says the jar decodes the channel's messages; its "Undecodable" count (the last
// column) must be 0 and "Num Msgs" (the third) above 0. A row of the channel with another type
// once it has 5 messages fails at once (the control without the jar).
//   java -cp lcm.jar:jchart2d.jar:arm_msgs.jar:DIR LcmSpyProbe CHANNEL TYPE TIMEOUT_S PNG [SPY ARGS]
// Exit 0 found, 1 not within TIMEOUT_S (every row seen is printed), 2 bad arguments. A screenshot
// of the screen (the spy's window) goes to PNG either way.
import java.awt.Rectangle;
import java.awt.Robot;
import java.awt.Toolkit;
import java.awt.Window;
import java.io.File;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import javax.accessibility.Accessible;
import javax.accessibility.AccessibleContext;
import javax.accessibility.AccessibleTable;
import javax.imageio.ImageIO;
import javax.swing.SwingUtilities;

public class LcmSpyProbe {
  // Every table row reachable from the open windows' accessible contexts, cells joined by " | ".
  static void rows(AccessibleContext ac, List<String> out) {
    if (ac == null) return;
    AccessibleTable t = ac.getAccessibleTable();
    if (t != null) {
      for (int r = 0; r < t.getAccessibleRowCount(); r++) {
        StringBuilder b = new StringBuilder();
        for (int c = 0; c < t.getAccessibleColumnCount(); c++) {
          Accessible cell = t.getAccessibleAt(r, c);
          String name = cell == null ? null : cell.getAccessibleContext().getAccessibleName();
          if (c > 0) b.append(" | ");
          b.append(name == null ? "" : name);
        }
        out.add(b.toString());
      }
    }
    for (int i = 0; i < ac.getAccessibleChildrenCount(); i++) {
      Accessible child = ac.getAccessibleChild(i);
      if (child != null) rows(child.getAccessibleContext(), out);
    }
  }

  static List<String> allRows() throws Exception {
    List<String> out = new ArrayList<>();
    SwingUtilities.invokeAndWait(() -> {
      for (Window w : Window.getWindows()) {
        if (w.isShowing()) rows(w.getAccessibleContext(), out);
      }
    });
    return out;
  }

  static void screenshot(String png) {
    try {
      Rectangle screen = new Rectangle(Toolkit.getDefaultToolkit().getScreenSize());
      ImageIO.write(new Robot().createScreenCapture(screen), "png", new File(png));
    } catch (Exception e) {
      System.out.println("no screenshot: " + e);
    }
  }

  public static void main(String[] a) throws Exception {
    if (a.length < 4) {
      System.err.println("usage: LcmSpyProbe CHANNEL TYPE TIMEOUT_S PNG [SPY ARGS...]");
      System.exit(2);
    }
    String channel = a[0], type = a[1], png = a[3];
    long end = System.nanoTime() + (long) (Double.parseDouble(a[2]) * 1e9);
    lcm.spy.Spy.main(Arrays.copyOfRange(a, 4, a.length));
    List<String> seen = new ArrayList<>();
    while (System.nanoTime() < end) {
      seen = allRows();
      for (String row : seen) {
        String[] cells = row.split(" \\| ");
        if (cells.length < 8 || !cells[0].equals(channel)) continue;
        long count = Long.parseLong(cells[2].trim());
        if (!cells[1].equals(type) && count >= 5) {
          screenshot(png);
          System.out.println("not decoded: " + row);
          System.exit(1);
        }
        if (cells[1].equals(type) && count > 0 && cells[7].trim().equals("0")) {
          Thread.sleep(1000);  // let the message counts and rates fill in for the picture
          screenshot(png);
          System.out.println("decoded: " + row);
          System.exit(0);
        }
      }
      Thread.sleep(200);
    }
    screenshot(png);
    System.out.println("not found: a row '" + channel + " | " + type + "'; rows seen:");
    for (String row : seen) System.out.println("  " + row);
    System.exit(1);
  }
}
