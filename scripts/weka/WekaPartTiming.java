// Times Weka's PART build and 10-fold CV (seed 1) in one JVM; prints key=value lines and the
// model text. Run as: java -cp weka.jar scripts/weka/WekaPartTiming.java FILE [PART options]
// With -Dnocv=true the CV is skipped. train_cpu_seconds is the building thread's CPU time
// (ThreadMXBean), which machine load inflates far less than wall time.
import java.io.BufferedReader;
import java.io.FileReader;
import java.lang.management.ManagementFactory;
import java.lang.management.ThreadMXBean;
import java.util.Arrays;
import java.util.Random;
import weka.classifiers.Evaluation;
import weka.classifiers.rules.PART;
import weka.core.Instances;

public class WekaPartTiming {
    public static void main(String[] args) throws Exception {
        Instances data = new Instances(new BufferedReader(new FileReader(args[0])));
        data.setClassIndex(data.numAttributes() - 1);
        String[] opts = Arrays.copyOfRange(args, 1, args.length);
        PART part = new PART();
        part.setOptions(opts.clone());
        ThreadMXBean mx = ManagementFactory.getThreadMXBean();
        long c0 = mx.getCurrentThreadCpuTime();
        long t0 = System.nanoTime();
        part.buildClassifier(data);
        long t1 = System.nanoTime();
        long c1 = mx.getCurrentThreadCpuTime();
        System.out.printf("rules=%d%n", (int) part.getMeasure("measureNumRules"));
        System.out.printf("train_seconds=%.4f%n", (t1 - t0) / 1e9);
        System.out.printf("train_cpu_seconds=%.4f%n", (c1 - c0) / 1e9);
        if (Boolean.getBoolean("nocv")) {
            System.out.print(part.toString().substring(part.toString().indexOf("PART decision list")));
            return;
        }
        PART fresh = new PART();
        fresh.setOptions(opts.clone());
        Evaluation eval = new Evaluation(data);
        long t2 = System.nanoTime();
        eval.crossValidateModel(fresh, data, 10, new Random(1));
        long t3 = System.nanoTime();
        System.out.printf("cv_accuracy=%.4f%n", eval.pctCorrect());
        System.out.printf("cv_seconds=%.4f%n", (t3 - t2) / 1e9);
        System.out.print(part.toString().substring(part.toString().indexOf("PART decision list")));
    }
}
